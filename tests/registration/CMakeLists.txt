# tests/registration/: the field mat, the camera model and calibration, the table's pose and the
# rays between photo and field, sealcal.
add_executable(table_pose_tests table_pose_test.cpp)
target_link_libraries(table_pose_tests PRIVATE autoseal_registration GTest::gtest_main)
autoseal_warnings(table_pose_tests)
gtest_discover_tests(table_pose_tests)

add_executable(plane_view_tests plane_view_test.cpp)
target_link_libraries(plane_view_tests PRIVATE autoseal_registration GTest::gtest_main)
autoseal_warnings(plane_view_tests)
gtest_discover_tests(plane_view_tests)

add_executable(machine_placement_tests machine_placement_test.cpp)
target_link_libraries(machine_placement_tests PRIVATE autoseal_registration GTest::gtest_main)
autoseal_warnings(machine_placement_tests)
gtest_discover_tests(machine_placement_tests)

add_executable(field_mat_drawing_tests field_mat_drawing_test.cpp)
target_link_libraries(field_mat_drawing_tests PRIVATE autoseal_registration GTest::gtest_main)
autoseal_warnings(field_mat_drawing_tests)
gtest_discover_tests(field_mat_drawing_tests)

# The whole registered chain on renders through known cameras (tests/vision/scene/camera_scene.h).
add_executable(registered_path_tests registered_path_test.cpp)
target_link_libraries(registered_path_tests PRIVATE autoseal_registration autoseal_test_scene GTest::gtest_main)
autoseal_warnings(registered_path_tests)
gtest_discover_tests(registered_path_tests DISCOVERY_TIMEOUT 60)

# sealcal mat / board as a subprocess: zlib's crc32 checks the PNG's pHYs chunk independently,
# poppler renders the PDFs back.
find_package(ZLIB REQUIRED)
find_package(PkgConfig REQUIRED)
pkg_check_modules(POPPLER_CPP REQUIRED IMPORTED_TARGET poppler-cpp)
add_executable(sealcal_print_tests sealcal_print_test.cpp)
target_link_libraries(sealcal_print_tests PRIVATE autoseal_registration autoseal_test_fixtures ZLIB::ZLIB PkgConfig::POPPLER_CPP GTest::gtest_main)
target_compile_definitions(sealcal_print_tests PRIVATE SEALCAL_EXE="$<TARGET_FILE:sealcal>")
add_dependencies(sealcal_print_tests sealcal)
autoseal_warnings(sealcal_print_tests)
gtest_discover_tests(sealcal_print_tests)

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
target_link_libraries(sealcal_camera_cli_tests PRIVATE autoseal_registration autoseal_test_fixtures GTest::gtest_main)
target_compile_definitions(sealcal_camera_cli_tests PRIVATE SEALCAL_EXE="$<TARGET_FILE:sealcal>"
  OPENCV_SAMPLE_DATA="/usr/share/doc/opencv-doc/examples/data")
add_dependencies(sealcal_camera_cli_tests sealcal)
autoseal_warnings(sealcal_camera_cli_tests)
gtest_discover_tests(sealcal_camera_cli_tests)

# Renders docs/img/calibration_views.png (run by hand; the output is committed).
add_executable(make_calibration_figure make_calibration_figure.cpp)
target_link_libraries(make_calibration_figure PRIVATE autoseal_test_chessboard opencv_imgcodecs)
autoseal_warnings(make_calibration_figure)

# sealcal check and sealpath --camera as programs, on renders.
add_executable(registered_cli_tests registered_cli_test.cpp)
target_link_libraries(registered_cli_tests PRIVATE autoseal_registration autoseal_test_scene autoseal_test_fixtures GTest::gtest_main)
target_compile_definitions(registered_cli_tests PRIVATE SEALCAL_EXE="$<TARGET_FILE:sealcal>" SEALPATH_EXE="$<TARGET_FILE:sealpath>")
add_dependencies(registered_cli_tests sealcal sealpath)
autoseal_warnings(registered_cli_tests)
gtest_discover_tests(registered_cli_tests DISCOVERY_TIMEOUT 60)

# sealcal teach against sealsim over real ptys (the harness of tests/sender: sealsim, sealsend home).
if(TARGET sealcal AND TARGET sealsim AND TARGET sealsend)
  find_package(nlohmann_json REQUIRED)
  add_executable(sealcal_teach_tests teach_cli_test.cpp)
  target_include_directories(sealcal_teach_tests PRIVATE ${PROJECT_SOURCE_DIR}/tests/sender)
  target_link_libraries(sealcal_teach_tests PRIVATE autoseal_registration autoseal_common
    nlohmann_json::nlohmann_json GTest::gtest_main)
  target_compile_definitions(sealcal_teach_tests PRIVATE SEALCAL_PATH="$<TARGET_FILE:sealcal>"
    SEALSEND_PATH="$<TARGET_FILE:sealsend>" SEALSIM_PATH="$<TARGET_FILE:sealsim>")
  add_dependencies(sealcal_teach_tests sealcal sealsend sealsim)
  autoseal_warnings(sealcal_teach_tests)
  gtest_discover_tests(sealcal_teach_tests DISCOVERY_TIMEOUT 30 PROPERTIES TIMEOUT 300
    ENVIRONMENT ${AUTOSEAL_TEST_STATE_HOME})
endif()
