# Integration: the real sender library (tests/support's PtyLine) drives a real sealsim process
# over its pty.
add_executable(sealsim_integration_tests sealsim_pty_test.cpp)
target_link_libraries(sealsim_integration_tests PRIVATE autoseal_test_host GTest::gtest_main)
target_compile_definitions(sealsim_integration_tests PRIVATE SEALSIM_PATH="$<TARGET_FILE:sealsim>")
add_dependencies(sealsim_integration_tests sealsim)
autoseal_warnings(sealsim_integration_tests)
gtest_discover_tests(sealsim_integration_tests PROPERTIES TIMEOUT 300 LABELS integration)
