# tests/sender/: the sender's session against the real firmware core in simulated time (unit),
# and sealsend itself against sealsim over a real pseudo-tty (integration).
add_executable(sender_unit_tests
  rtt_estimator_test.cpp
  session_sim_test.cpp
)
target_link_libraries(sender_unit_tests PRIVATE autoseal_sender autoseal_sim GTest::gtest_main)
autoseal_warnings(sender_unit_tests)
gtest_discover_tests(sender_unit_tests DISCOVERY_TIMEOUT 30)
