# sim/: the controller on the host. autoseal_plant (plant/) is the physical model on its own;
# autoseal_sim puts the firmware core on a simulated board; avr/ (autoseal_avr_machine) runs the
# real sealfw.elf in simavr on the same plant; sealsim serves either on a pseudo-tty.
add_subdirectory(plant)

add_library(autoseal_sim STATIC
  src/machine.cpp
  src/reference_paths.cpp
  src/sim_config.cpp
  src/sim_machine.cpp
)
target_include_directories(autoseal_sim PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(autoseal_sim PUBLIC autoseal_core autoseal_plant)
autoseal_warnings(autoseal_sim)

find_package(OpenCV REQUIRED core imgproc imgcodecs)
find_package(CLI11 CONFIG REQUIRED)
add_library(autoseal_sim_tools STATIC src/fault_injector.cpp src/path_plot.cpp)
target_include_directories(autoseal_sim_tools PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_include_directories(autoseal_sim_tools SYSTEM PRIVATE ${OpenCV_INCLUDE_DIRS})
target_link_libraries(autoseal_sim_tools PRIVATE opencv_core opencv_imgproc opencv_imgcodecs)
autoseal_warnings(autoseal_sim_tools)

# Hardware in the loop needs libsimavr and libelf (Debian: libsimavr-dev, libelf-dev); without
# them sealsim still builds and --firmware says what is missing.
find_package(PkgConfig REQUIRED)
pkg_check_modules(SIMAVR IMPORTED_TARGET simavr)
pkg_check_modules(LIBELF IMPORTED_TARGET libelf)
if(SIMAVR_FOUND AND LIBELF_FOUND)
  add_subdirectory(avr)
else()
  message(STATUS "simavr or libelf not found: no sealsim --firmware, no hardware-in-the-loop tests")
endif()

# sealsim's own parts (src/sealsim/): the pty link, the code trace, the contour tracker, the stats,
# the fault schedule and the pacer, tied together by the loop in sealsim_main.cpp. Its output goes
# through host/output_queue (autoseal_output_queue, which depends on nothing of the project).
add_executable(sealsim
  src/sealsim_main.cpp
  src/sealsim/bead_recorder.cpp
  src/sealsim/code_trace.cpp
  src/sealsim/contour_tracker.cpp
  src/sealsim/eeprom_store.cpp
  src/sealsim/fault_schedule.cpp
  src/sealsim/motion_trace.cpp
  src/sealsim/pacer.cpp
  src/sealsim/pty_link.cpp
  src/sealsim/sign_on_reset.cpp
  src/sealsim/run_stats.cpp
  src/sealsim/table_options.cpp
)
# autoseal_codes_file: its atomic_write.h, for the --eeprom file.
target_link_libraries(sealsim PRIVATE autoseal_sim autoseal_sim_tools autoseal_output_queue
  autoseal_codes_file CLI11::CLI11)
if(TARGET autoseal_avr_machine)
  target_link_libraries(sealsim PRIVATE autoseal_avr_machine)
  target_compile_definitions(sealsim PRIVATE AUTOSEAL_HAVE_SIMAVR=1)
endif()
autoseal_warnings(sealsim)
# GCC 12 reports a false null dereference inside CLI11's string splitting (inlined std::vector
# relocation); only this translation unit includes CLI11.
target_compile_options(sealsim PRIVATE -Wno-null-dereference)
