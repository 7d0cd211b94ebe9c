# tests/sender/: each part of the sender alone with scripted answers and made-up time, the whole
# session against the real firmware core in simulated time (unit), and sealsend itself against
# sealsim over a real pseudo-tty (integration).
add_executable(sender_unit_tests
  code_stream_test.cpp
  command_channel_test.cpp
  foreign_firmware_test.cpp
  handshake_test.cpp
  machine_frame_test.cpp
  machine_session_test.cpp
  operator_buttons_test.cpp
  rtt_estimator_test.cpp
  session_faults_test.cpp
  session_sim_test.cpp
  verdict_test.cpp
)
target_link_libraries(sender_unit_tests PRIVATE autoseal_test_host GTest::gtest_main)
autoseal_warnings(sender_unit_tests)
gtest_discover_tests(sender_unit_tests DISCOVERY_TIMEOUT 30)

# How `--port auto` chooses (no USB device needed).
if(TARGET sealsend_ports)
  add_executable(port_choice_tests port_choice_test.cpp)
  target_link_libraries(port_choice_tests PRIVATE sealsend_ports GTest::gtest_main)
  autoseal_warnings(port_choice_tests)
  gtest_discover_tests(port_choice_tests DISCOVERY_TIMEOUT 30)
endif()

# The jog's keys (sealsend_machine, shared by sealsend jog and sealcal teach).
if(TARGET sealsend_machine)
  add_executable(jog_keys_tests jog_keys_test.cpp)
  target_link_libraries(jog_keys_tests PRIVATE sealsend_machine GTest::gtest_main)
  autoseal_warnings(jog_keys_tests)
  gtest_discover_tests(jog_keys_tests DISCOVERY_TIMEOUT 30)
endif()

# Integration: the sealsend program against sealsim over a real pty (and against nothing).
if(TARGET sealsend AND TARGET sealsim)
  find_package(nlohmann_json REQUIRED)
  add_executable(sealsend_cli_tests sealsend_cli_test.cpp port_reopen_test.cpp machine_cli_test.cpp job_log_test.cpp)
  # autoseal_sim: the benchmark's closed contour (reference_paths.h) as a job.
  target_link_libraries(sealsend_cli_tests PRIVATE autoseal_common autoseal_sim nlohmann_json::nlohmann_json GTest::gtest_main)
  target_compile_definitions(sealsend_cli_tests PRIVATE
    SEALSEND_PATH="$<TARGET_FILE:sealsend>" SEALSIM_PATH="$<TARGET_FILE:sealsim>")
  add_dependencies(sealsend_cli_tests sealsend sealsim)
  autoseal_warnings(sealsend_cli_tests)
  gtest_discover_tests(sealsend_cli_tests DISCOVERY_TIMEOUT 30 PROPERTIES TIMEOUT 300
    ENVIRONMENT ${AUTOSEAL_TEST_STATE_HOME})
endif()
