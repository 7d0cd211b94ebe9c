# host/output_queue/: bounded output drained by a writer thread of its own, so that a reader who
# stops reading (a paused pager, a full pipe) never stalls the program writing. Used by sealsend
# and sealsim; depends on nothing of the project.
find_package(Threads REQUIRED)
add_library(autoseal_output_queue STATIC src/output_queue.cpp)
target_include_directories(autoseal_output_queue PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(autoseal_output_queue PUBLIC Threads::Threads)
target_compile_features(autoseal_output_queue PUBLIC cxx_std_20)
autoseal_warnings(autoseal_output_queue)
