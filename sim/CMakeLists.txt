# sim/: the controller on the host. autoseal_plant (plant/) is the physical model on its own;
# autoseal_sim puts the firmware core on a simulated board; sealsim serves it on a pseudo-tty.
add_subdirectory(plant)

add_library(autoseal_sim STATIC
  src/job_client.cpp
  src/reference_paths.cpp
  src/sim_config.cpp
  src/sim_machine.cpp
)
target_include_directories(autoseal_sim PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(autoseal_sim PUBLIC autoseal_core autoseal_plant)
autoseal_warnings(autoseal_sim)
