# Integration: the real sender library (tests/support's PtyLine) drives a real sealsim process
# over its pty.
add_executable(sealsim_integration_tests sealsim_pty_test.cpp)
target_link_libraries(sealsim_integration_tests PRIVATE autoseal_test_host GTest::gtest_main)
target_compile_definitions(sealsim_integration_tests PRIVATE SEALSIM_PATH="$<TARGET_FILE:sealsim>")
add_dependencies(sealsim_integration_tests sealsim)
autoseal_warnings(sealsim_integration_tests)
gtest_discover_tests(sealsim_integration_tests PROPERTIES TIMEOUT 300 LABELS integration
  ENVIRONMENT ${AUTOSEAL_TEST_STATE_HOME})

# sealsim's --config refusals and --help, through the binary.
add_executable(sealsim_config_tests sealsim_config_test.cpp)
target_link_libraries(sealsim_config_tests PRIVATE autoseal_sim GTest::gtest_main)
target_compile_definitions(sealsim_config_tests PRIVATE SEALSIM_PATH="$<TARGET_FILE:sealsim>")
add_dependencies(sealsim_config_tests sealsim)
autoseal_warnings(sealsim_config_tests)
gtest_discover_tests(sealsim_config_tests PROPERTIES TIMEOUT 120 LABELS integration
  ENVIRONMENT ${AUTOSEAL_TEST_STATE_HOME})

# sealsim's --eeprom file across restarts: a raw-frame client (tests/support) on its pty.
add_executable(sealsim_settings_tests sealsim_settings_test.cpp)
# process.h: the sender tests' child-process helper (kill and reap on every path), reused.
target_include_directories(sealsim_settings_tests PRIVATE ${PROJECT_SOURCE_DIR}/tests/sender)
target_link_libraries(sealsim_settings_tests PRIVATE autoseal_test_host GTest::gtest_main)
target_compile_definitions(sealsim_settings_tests PRIVATE SEALSIM_PATH="$<TARGET_FILE:sealsim>")
add_dependencies(sealsim_settings_tests sealsim)
autoseal_warnings(sealsim_settings_tests)
gtest_discover_tests(sealsim_settings_tests PROPERTIES TIMEOUT 120 LABELS integration)
