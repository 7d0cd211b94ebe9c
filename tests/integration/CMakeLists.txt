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

# sealsim's simulated machine: the table options, the motion trace, the plot; homing and travel
# moves (SealsimMachineHoming.*) need the core's homing.
add_executable(sealsim_machine_tests sealsim_machine_test.cpp)
target_link_libraries(sealsim_machine_tests PRIVATE autoseal_common GTest::gtest_main)
target_compile_definitions(sealsim_machine_tests PRIVATE SEALSIM_PATH="$<TARGET_FILE:sealsim>")
add_dependencies(sealsim_machine_tests sealsim)
autoseal_warnings(sealsim_machine_tests)
gtest_discover_tests(sealsim_machine_tests PROPERTIES TIMEOUT 120 LABELS integration
  ENVIRONMENT ${AUTOSEAL_TEST_STATE_HOME})

# The --plot writer on its own.
add_executable(path_plot_tests path_plot_test.cpp)
target_link_libraries(path_plot_tests PRIVATE autoseal_sim_tools GTest::gtest_main)
autoseal_warnings(path_plot_tests)
gtest_discover_tests(path_plot_tests PROPERTIES TIMEOUT 60 LABELS integration)

# sim::ControllerView from the wire and from the host core.
add_executable(machine_view_tests machine_view_test.cpp)
target_link_libraries(machine_view_tests PRIVATE autoseal_sim GTest::gtest_main)
autoseal_warnings(machine_view_tests)
gtest_discover_tests(machine_view_tests PROPERTIES TIMEOUT 60 LABELS integration)

# sealsim's --eeprom file across restarts: a raw-frame client (tests/support) on its pty.
add_executable(sealsim_settings_tests sealsim_settings_test.cpp)
# process.h: the sender tests' child-process helper (kill and reap on every path), reused.
target_include_directories(sealsim_settings_tests PRIVATE ${PROJECT_SOURCE_DIR}/tests/sender)
target_link_libraries(sealsim_settings_tests PRIVATE autoseal_test_host GTest::gtest_main)
target_compile_definitions(sealsim_settings_tests PRIVATE SEALSIM_PATH="$<TARGET_FILE:sealsim>")
add_dependencies(sealsim_settings_tests sealsim)
autoseal_warnings(sealsim_settings_tests)
gtest_discover_tests(sealsim_settings_tests PROPERTIES TIMEOUT 120 LABELS integration)

# sealsim --bootloader's reset by avrdude's sign-on, alone (its source built in).
add_executable(sign_on_reset_tests sign_on_reset_test.cpp ${PROJECT_SOURCE_DIR}/sim/src/sealsim/sign_on_reset.cpp)
target_include_directories(sign_on_reset_tests PRIVATE ${PROJECT_SOURCE_DIR}/sim/src/sealsim)
target_link_libraries(sign_on_reset_tests PRIVATE GTest::gtest_main)
autoseal_warnings(sign_on_reset_tests)
gtest_discover_tests(sign_on_reset_tests LABELS integration)
