# tests/: one folder per part under test; each registers its GoogleTest cases with CTest.
foreach(part common vision plant controller sender integration hil bench bench_controller bench_sender)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${part}/CMakeLists.txt)
    add_subdirectory(${part})
  endif()
endforeach()
