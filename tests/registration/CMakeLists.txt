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
target_link_libraries(sealcal_print_tests PRIVATE autoseal_registration ZLIB::ZLIB PkgConfig::POPPLER_CPP GTest::gtest_main)
target_compile_definitions(sealcal_print_tests PRIVATE SEALCAL_EXE="$<TARGET_FILE:sealcal>")
add_dependencies(sealcal_print_tests sealcal)
autoseal_warnings(sealcal_print_tests)
gtest_discover_tests(sealcal_print_tests)
