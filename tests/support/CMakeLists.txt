# tests/support/: the host end the tests share, always the real sender library (host/sender's
# StreamSession): in process against a simulated machine in simulated time (simulated_line.h),
# or over a pseudo-tty against a sealsim process in wall-clock time (pty_line.h).
add_library(autoseal_test_host STATIC src/pty_line.cpp)
target_include_directories(autoseal_test_host PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(autoseal_test_host PUBLIC autoseal_sender autoseal_sim)
autoseal_warnings(autoseal_test_host)

# Header-only fixtures for tests that need none of the above (program_dir.h).
add_library(autoseal_test_fixtures INTERFACE)
target_include_directories(autoseal_test_fixtures INTERFACE ${CMAKE_CURRENT_SOURCE_DIR}/include)
