add_executable(common_tests
  direction_code_test.cpp
  crc16_test.cpp
  cobs_test.cpp
  frame_test.cpp
  messages_test.cpp
  protocol_doc_test.cpp
)
target_link_libraries(common_tests PRIVATE autoseal_common GTest::gtest_main)
target_compile_definitions(common_tests PRIVATE
  AUTOSEAL_PROTOCOL_DOC="${PROJECT_SOURCE_DIR}/docs/protocol.md")
autoseal_warnings(common_tests)
gtest_discover_tests(common_tests)
