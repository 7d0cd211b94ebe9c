# host/: the programs a user runs on the PC. vision/ + sealpath (photo -> codes), sender/ + sealsend;
# output_queue/: the bounded output of sealsend and sealsim (sim/ links it too); bead/: the
# dispenser and bead model sealsim runs (below both, for a sender's prediction too).
foreach(part output_queue bead codes_file vision registration sealpath sealcal sender sealsend)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${part}/CMakeLists.txt)
    add_subdirectory(${part})
  endif()
endforeach()
