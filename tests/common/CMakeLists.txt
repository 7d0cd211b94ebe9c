add_executable(common_tests
  direction_code_test.cpp
  crc16_test.cpp
  cobs_test.cpp
  frame_test.cpp
  messages_test.cpp
)
target_link_libraries(common_tests PRIVATE autoseal_common GTest::gtest_main)
autoseal_warnings(common_tests)
gtest_discover_tests(common_tests)
