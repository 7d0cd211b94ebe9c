# firmware/core: the portable controller (protocol endpoint, code queue, states, motion, safety).
# C++14 without the standard library, no heap: the same sources build for the ATmega2560 and for
# the host (sealsim, unit tests).
set(AUTOSEAL_QUEUE_CAPACITY 512 CACHE STRING "Code queue capacity (power of two), reported in HELLO")
set(AUTOSEAL_FIRMWARE_VERSION 0.2.0 CACHE STRING "The firmware's version, reported in HELLO (MAJOR.MINOR.PATCH, each 0..255)")
if(NOT AUTOSEAL_FIRMWARE_VERSION MATCHES "^([0-9]+)\\.([0-9]+)\\.([0-9]+)$")
  message(FATAL_ERROR "AUTOSEAL_FIRMWARE_VERSION is '${AUTOSEAL_FIRMWARE_VERSION}': expected MAJOR.MINOR.PATCH, e.g. 0.2.0")
endif()
set(_fw_version ${CMAKE_MATCH_1} ${CMAKE_MATCH_2} ${CMAKE_MATCH_3})
foreach(part IN LISTS _fw_version)
  if(part GREATER 255)
    message(FATAL_ERROR "AUTOSEAL_FIRMWARE_VERSION is '${AUTOSEAL_FIRMWARE_VERSION}': each part is 0..255 (one HELLO byte)")
  endif()
endforeach()
list(GET _fw_version 0 _fw_major)
list(GET _fw_version 1 _fw_minor)
list(GET _fw_version 2 _fw_patch)

add_library(autoseal_core STATIC
  src/code_completion.cpp
  src/code_queue.cpp
  src/controller_endpoint.cpp
  src/controller_safety.cpp
  src/controller_settings.cpp
  src/controller_states.cpp
  src/motion.cpp
  src/travel_move.cpp
  src/controller_moves.cpp
  src/controller_homing.cpp
)
target_include_directories(autoseal_core PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(autoseal_core PUBLIC autoseal_common)
target_compile_definitions(autoseal_core PUBLIC AUTOSEAL_QUEUE_CAPACITY=${AUTOSEAL_QUEUE_CAPACITY}
  AUTOSEAL_FIRMWARE_MAJOR=${_fw_major} AUTOSEAL_FIRMWARE_MINOR=${_fw_minor}
  AUTOSEAL_FIRMWARE_PATCH=${_fw_patch})
if(AUTOSEAL_TARGET_AVR)
  target_compile_options(autoseal_core PRIVATE -std=gnu++14)
else()
  set_target_properties(autoseal_core PROPERTIES CXX_STANDARD 14 CXX_EXTENSIONS OFF)
  target_compile_options(autoseal_core PRIVATE -fno-exceptions -fno-rtti)
endif()
autoseal_warnings(autoseal_core)

if(AUTOSEAL_TARGET_AVR)
  # Flash/RAM of the core alone, printed at build time (see size_check/core_size_check.cpp).
  add_executable(core_size_check.elf size_check/core_size_check.cpp)
  target_link_libraries(core_size_check.elf PRIVATE autoseal_core)
  target_compile_options(core_size_check.elf PRIVATE -std=gnu++14)
  autoseal_warnings(core_size_check.elf)
  add_custom_command(TARGET core_size_check.elf POST_BUILD
    COMMAND ${AVR_SIZE} --format=avr --mcu=${AVR_MCU} $<TARGET_FILE:core_size_check.elf>
    COMMENT "Portable core: flash/RAM on the ${AVR_MCU}")
endif()
