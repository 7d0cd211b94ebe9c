# tests/registration/: the field mat, the camera model and the sealcal program.
add_executable(field_mat_drawing_tests field_mat_drawing_test.cpp)
target_link_libraries(field_mat_drawing_tests PRIVATE autoseal_registration GTest::gtest_main)
autoseal_warnings(field_mat_drawing_tests)
gtest_discover_tests(field_mat_drawing_tests)
