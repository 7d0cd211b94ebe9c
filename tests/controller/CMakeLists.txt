# Core unit tests: the firmware core on the simulated board (tests/controller/rig.h).
add_executable(controller_tests controller_test.cpp code_queue_test.cpp)
target_link_libraries(controller_tests PRIVATE autoseal_sim GTest::gtest_main)
autoseal_warnings(controller_tests)
gtest_discover_tests(controller_tests PROPERTIES LABELS controller)
