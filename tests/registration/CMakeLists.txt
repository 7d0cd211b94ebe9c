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
