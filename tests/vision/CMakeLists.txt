# tests/vision/: the codes file, each vision stage, synthetic photos with known outlines, real photos,
# and the sealpath program's exit codes.
add_executable(codes_file_tests codes_file_test.cpp)
target_link_libraries(codes_file_tests PRIVATE autoseal_codes_file GTest::gtest_main)
autoseal_warnings(codes_file_tests)
gtest_discover_tests(codes_file_tests)
