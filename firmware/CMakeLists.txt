# firmware/: the robot controller. boards/mega2560 is the ATmega2560 image (firmware preset).
# core/ is the portable controller; it builds for both, so the AVR build checks it compiles.
if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/core/CMakeLists.txt)
  add_subdirectory(core)
endif()
if(AUTOSEAL_TARGET_AVR)
  add_subdirectory(boards/mega2560)
endif()
