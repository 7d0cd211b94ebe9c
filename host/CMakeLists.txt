# host/: the programs a user runs on the PC. vision/ + sealpath (photo -> codes), sender/ + sealsend.
foreach(part codes_file vision sealpath sender sealsend)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${part}/CMakeLists.txt)
    add_subdirectory(${part})
  endif()
endforeach()
