# tests/: one folder per part under test; each registers its GoogleTest cases with CTest.
# sealsim without --eeprom keeps its EEPROM file under $XDG_STATE_HOME: the tests that start it
# get a directory of the build's (ENVIRONMENT ${AUTOSEAL_TEST_STATE_HOME}), never the user's.
set(AUTOSEAL_TEST_STATE_HOME "XDG_STATE_HOME=${CMAKE_BINARY_DIR}/test-state")
# support/ first: the host end the other folders' tests link (autoseal_test_host).
foreach(part support common bead vision registration plant controller output_queue sender integration hil bench
             bench_controller bench_sender)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${part}/CMakeLists.txt)
    add_subdirectory(${part})
  endif()
endforeach()
