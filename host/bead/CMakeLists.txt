# host/bead/: the sealant bead a job lays: the dispenser's flow (dead times and lag after the
# valve), the volume deposited per mm along the carriage's path, the bead's figures and its
# plot. sealsim models the bead of the run it simulates; it lives here, below both the simulator
# and the host tools, so that a sender's prediction can use the same model.
find_package(OpenCV REQUIRED COMPONENTS core imgproc imgcodecs)
add_library(autoseal_bead STATIC src/dispenser.cpp src/bead_profile.cpp src/bead_plot.cpp
            src/tool_speed.cpp)
target_include_directories(autoseal_bead PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(autoseal_bead PRIVATE opencv_core opencv_imgproc opencv_imgcodecs)
target_compile_features(autoseal_bead PUBLIC cxx_std_20)
autoseal_warnings(autoseal_bead)
