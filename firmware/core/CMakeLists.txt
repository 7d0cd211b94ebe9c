# firmware/core: the portable controller (protocol endpoint, code queue, states, motion, safety).
# C++14 without the standard library, no heap: the same sources build for the ATmega2560 and for
# the host (sealsim, unit tests).
set(AUTOSEAL_QUEUE_CAPACITY 512 CACHE STRING "Code queue capacity (power of two), reported in HELLO")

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
target_compile_definitions(autoseal_core PUBLIC AUTOSEAL_QUEUE_CAPACITY=${AUTOSEAL_QUEUE_CAPACITY})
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
