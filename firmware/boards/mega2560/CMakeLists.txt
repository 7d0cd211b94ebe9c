# sealfw.elf / sealfw.hex for the Arduino Mega 2560, and `flash` to write it with avrdude.
add_executable(sealfw.elf main.cpp board.cpp)
target_link_libraries(sealfw.elf PRIVATE autoseal_core)
target_include_directories(sealfw.elf PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
target_compile_options(sealfw.elf PRIVATE -std=gnu++14)
autoseal_warnings(sealfw.elf)
target_link_options(sealfw.elf PRIVATE -Wl,-Map=${CMAKE_CURRENT_BINARY_DIR}/sealfw.map)

add_custom_command(TARGET sealfw.elf POST_BUILD
  COMMAND ${AVR_OBJCOPY} -O ihex -R .eeprom $<TARGET_FILE:sealfw.elf> ${CMAKE_BINARY_DIR}/sealfw.hex
  COMMAND ${CMAKE_COMMAND} -E copy $<TARGET_FILE:sealfw.elf> ${CMAKE_BINARY_DIR}/sealfw.elf
  COMMAND ${AVR_SIZE} --format=avr --mcu=${AVR_MCU} $<TARGET_FILE:sealfw.elf>
  BYPRODUCTS ${CMAKE_BINARY_DIR}/sealfw.hex ${CMAKE_BINARY_DIR}/sealfw.elf
  COMMENT "sealfw.hex and flash/RAM use")

set(AVRDUDE_PORT /dev/ttyACM0 CACHE STRING "Serial port of the board for `flash`")
set(AVRDUDE_BAUD 115200 CACHE STRING "Bootloader baud rate for `flash`")
add_custom_target(flash
  COMMAND ${AVRDUDE} -c wiring -p m2560 -P ${AVRDUDE_PORT} -b ${AVRDUDE_BAUD} -D
          -U flash:w:${CMAKE_BINARY_DIR}/sealfw.hex:i
  DEPENDS sealfw.elf
  USES_TERMINAL
  COMMENT "Flashing sealfw.hex to ${AVRDUDE_PORT}")
