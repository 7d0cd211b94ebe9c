# firmware/: the robot controller. boards/mega2560 is the ATmega2560 image (firmware preset).
if(AUTOSEAL_TARGET_AVR)
  add_subdirectory(boards/mega2560)
  return()
endif()
if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/core/CMakeLists.txt)
  add_subdirectory(core)
endif()
