# tests/vision/: the codes file, each vision stage, synthetic photos with known outlines, real photos,
# and the sealpath program's exit codes.
add_executable(codes_file_tests codes_file_test.cpp)
target_link_libraries(codes_file_tests PRIVATE autoseal_codes_file GTest::gtest_main)
autoseal_warnings(codes_file_tests)
gtest_discover_tests(codes_file_tests)

# Synthetic photos with known outlines (tests, benchmark, the bundled sample).
# camera_scene: the same through a known camera (K, distortion, pose), the mat and a prism part.
add_library(autoseal_test_scene STATIC scene/scene.cpp scene/camera_scene.cpp)
target_include_directories(autoseal_test_scene PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(autoseal_test_scene PUBLIC autoseal_vision autoseal_registration)
autoseal_warnings(autoseal_test_scene)

add_executable(vision_synthetic_tests synthetic_photo_test.cpp)
target_link_libraries(vision_synthetic_tests PRIVATE autoseal_vision autoseal_test_scene GTest::gtest_main)
autoseal_warnings(vision_synthetic_tests)
gtest_discover_tests(vision_synthetic_tests DISCOVERY_TIMEOUT 60)

# Renders samples/engine_block.jpg and its true outline (run by hand; the outputs are committed).
add_executable(make_sample make_sample.cpp)
target_link_libraries(make_sample PRIVATE autoseal_test_scene)
autoseal_warnings(make_sample)

# The camera-scene renderer against its own truth (markers, top outline, walls, chessboards).
add_executable(camera_scene_tests camera_scene_test.cpp)
target_link_libraries(camera_scene_tests PRIVATE autoseal_test_scene GTest::gtest_main)
autoseal_warnings(camera_scene_tests)
gtest_discover_tests(camera_scene_tests DISCOVERY_TIMEOUT 60)

# Renders a registered sample (a tall part on the mat through a webcam) and its truth (run by hand).
add_executable(make_registered_sample make_registered_sample.cpp)
target_link_libraries(make_registered_sample PRIVATE autoseal_test_scene)
autoseal_warnings(make_registered_sample)

add_executable(vision_stage_tests stages_test.cpp)
target_link_libraries(vision_stage_tests PRIVATE autoseal_vision autoseal_test_scene GTest::gtest_main)
autoseal_warnings(vision_stage_tests)
gtest_discover_tests(vision_stage_tests)

add_executable(sealpath_cli_tests sealpath_cli_test.cpp)
target_link_libraries(sealpath_cli_tests PRIVATE autoseal_codes_file autoseal_test_scene autoseal_test_fixtures GTest::gtest_main)
target_compile_definitions(sealpath_cli_tests PRIVATE SEALPATH_EXE="$<TARGET_FILE:sealpath>")
add_dependencies(sealpath_cli_tests sealpath)
autoseal_warnings(sealpath_cli_tests)
gtest_discover_tests(sealpath_cli_tests)

add_executable(vision_real_photo_tests real_photo_test.cpp)
target_link_libraries(vision_real_photo_tests PRIVATE autoseal_vision GTest::gtest_main)
autoseal_warnings(vision_real_photo_tests)
gtest_discover_tests(vision_real_photo_tests)

add_executable(gcode_tests gcode_test.cpp)
target_link_libraries(gcode_tests PRIVATE autoseal_codes_file GTest::gtest_main)
autoseal_warnings(gcode_tests)
gtest_discover_tests(gcode_tests)

# sealpath --gcode on the bundled sample, the G-code parsed back into the codes file's points.
add_executable(sealpath_gcode_tests sealpath_gcode_test.cpp)
target_link_libraries(sealpath_gcode_tests PRIVATE autoseal_codes_file autoseal_test_fixtures GTest::gtest_main)
target_compile_definitions(sealpath_gcode_tests PRIVATE SEALPATH_EXE="$<TARGET_FILE:sealpath>"
                           SAMPLE_PHOTO="${CMAKE_SOURCE_DIR}/samples/engine_block.jpg"
                           DOCS_VISION_MD="${CMAKE_SOURCE_DIR}/docs/vision.md")
add_dependencies(sealpath_gcode_tests sealpath)
autoseal_warnings(sealpath_gcode_tests)
gtest_discover_tests(sealpath_gcode_tests)
