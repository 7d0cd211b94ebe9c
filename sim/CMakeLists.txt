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

find_package(OpenCV REQUIRED core imgproc imgcodecs)
find_package(CLI11 CONFIG REQUIRED)
add_library(autoseal_sim_tools STATIC src/fault_injector.cpp src/path_plot.cpp)
target_include_directories(autoseal_sim_tools PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_include_directories(autoseal_sim_tools SYSTEM PRIVATE ${OpenCV_INCLUDE_DIRS})
target_link_libraries(autoseal_sim_tools PRIVATE opencv_core opencv_imgproc opencv_imgcodecs)
autoseal_warnings(autoseal_sim_tools)

add_executable(sealsim src/sealsim_main.cpp)
target_link_libraries(sealsim PRIVATE autoseal_sim autoseal_sim_tools CLI11::CLI11)
autoseal_warnings(sealsim)
# GCC 12 reports a false null dereference inside CLI11's string splitting (inlined std::vector
# relocation); only this translation unit includes CLI11.
target_compile_options(sealsim PRIVATE -Wno-null-dereference)
