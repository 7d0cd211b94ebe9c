# tests/: one folder per part under test; each registers its GoogleTest cases with CTest.
# support/ first: the host end the other folders' tests link (autoseal_test_host).
foreach(part support common vision plant controller output_queue sender integration hil bench
             bench_controller bench_sender)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${part}/CMakeLists.txt)
    add_subdirectory(${part})
  endif()
endforeach()
