# Core unit tests: the firmware core on the simulated board (tests/controller/rig.h).
add_executable(controller_tests controller_test.cpp code_queue_test.cpp path_reference_test.cpp config_params_test.cpp
  fixed_point_test.cpp settings_test.cpp uart_errors_test.cpp
  homing_test.cpp travel_move_test.cpp limits_test.cpp buttons_test.cpp)
target_link_libraries(controller_tests PRIVATE autoseal_sim GTest::gtest_main)
target_compile_definitions(controller_tests PRIVATE
  AUTOSEAL_ARCHITECTURE_DOC="${PROJECT_SOURCE_DIR}/docs/architecture.md")
autoseal_warnings(controller_tests)
gtest_discover_tests(controller_tests PROPERTIES LABELS controller)
