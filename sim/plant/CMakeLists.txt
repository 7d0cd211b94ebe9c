# autoseal_plant: the motors, encoders, screws and carriages, shared by sealsim and the later
# simavr hardware-in-the-loop rig, with the travel, hard stops and limit switches. Knows nothing of
# the firmware core. The dispenser behind the valve is host/bead's model, its parameters here.
add_library(autoseal_plant STATIC src/plant.cpp src/limit_switch.cpp)
target_include_directories(autoseal_plant PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(autoseal_plant PUBLIC autoseal_bead)
autoseal_warnings(autoseal_plant)
