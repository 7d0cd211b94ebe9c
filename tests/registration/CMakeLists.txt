# tests/registration/: camera.yml, the chessboard calibration (OpenCV's sample photos and synthetic
# views through a known camera) and `sealcal camera` as a program.
find_package(OpenCV REQUIRED COMPONENTS core imgproc imgcodecs calib3d)

# Test fixture: chessboard photos through a known camera.
add_library(autoseal_test_chessboard STATIC chessboard_render.cpp)
target_include_directories(autoseal_test_chessboard PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(autoseal_test_chessboard PUBLIC opencv_core opencv_imgproc opencv_calib3d)
target_include_directories(autoseal_test_chessboard SYSTEM PUBLIC ${OpenCV_INCLUDE_DIRS})
autoseal_warnings(autoseal_test_chessboard)

add_executable(camera_calibration_tests camera_file_test.cpp calibration_test.cpp)
target_link_libraries(camera_calibration_tests PRIVATE autoseal_registration autoseal_test_chessboard GTest::gtest_main)
target_compile_definitions(camera_calibration_tests PRIVATE
  OPENCV_SAMPLE_DATA="/usr/share/doc/opencv-doc/examples/data")
autoseal_warnings(camera_calibration_tests)
gtest_discover_tests(camera_calibration_tests DISCOVERY_TIMEOUT 60)

add_executable(sealcal_camera_cli_tests sealcal_camera_cli_test.cpp)
target_link_libraries(sealcal_camera_cli_tests PRIVATE autoseal_registration GTest::gtest_main)
target_compile_definitions(sealcal_camera_cli_tests PRIVATE SEALCAL_EXE="$<TARGET_FILE:sealcal>"
  OPENCV_SAMPLE_DATA="/usr/share/doc/opencv-doc/examples/data")
add_dependencies(sealcal_camera_cli_tests sealcal)
autoseal_warnings(sealcal_camera_cli_tests)
gtest_discover_tests(sealcal_camera_cli_tests)

# Renders docs/img/calibration_views.png (run by hand; the output is committed).
add_executable(make_calibration_figure make_calibration_figure.cpp)
target_link_libraries(make_calibration_figure PRIVATE autoseal_test_chessboard opencv_imgcodecs)
autoseal_warnings(make_calibration_figure)
