# The controller benchmark: a program to run by hand or in CI logs, not a timed test.
add_executable(controller_bench controller_bench.cpp)
target_link_libraries(controller_bench PRIVATE autoseal_test_host)
autoseal_warnings(controller_bench)
