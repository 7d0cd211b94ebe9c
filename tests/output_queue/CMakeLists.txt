# tests/output_queue/: the bounded output queue of sealsend and sealsim, against real pipes.
add_executable(output_queue_tests output_queue_test.cpp)
target_link_libraries(output_queue_tests PRIVATE autoseal_output_queue GTest::gtest_main)
autoseal_warnings(output_queue_tests)
gtest_discover_tests(output_queue_tests DISCOVERY_TIMEOUT 30)
