# Toolchain file: cross-compile for the ATmega2560 (Arduino Mega 2560) with Debian's avr-gcc.
set(CMAKE_SYSTEM_NAME Generic)
set(CMAKE_SYSTEM_PROCESSOR avr)

set(AVR_MCU atmega2560 CACHE STRING "AVR part, as avr-gcc -mmcu names it")
set(AVR_F_CPU 16000000UL CACHE STRING "CPU clock in Hz")

find_program(CMAKE_C_COMPILER avr-gcc REQUIRED)
find_program(CMAKE_CXX_COMPILER avr-g++ REQUIRED)
# LTO objects in static libraries need the plugin-aware archiver.
find_program(CMAKE_AR avr-gcc-ar REQUIRED)
find_program(CMAKE_RANLIB avr-gcc-ranlib REQUIRED)
find_program(AVR_OBJCOPY avr-objcopy REQUIRED)
find_program(AVR_SIZE avr-size REQUIRED)
find_program(AVRDUDE avrdude)

set(CMAKE_TRY_COMPILE_TARGET_TYPE STATIC_LIBRARY)
set(CMAKE_FIND_ROOT_PATH_MODE_PROGRAM NEVER)
set(CMAKE_FIND_ROOT_PATH_MODE_LIBRARY ONLY)
set(CMAKE_FIND_ROOT_PATH_MODE_INCLUDE ONLY)

set(_avr_flags "-mmcu=${AVR_MCU} -DF_CPU=${AVR_F_CPU} -ffunction-sections -fdata-sections")
set(CMAKE_C_FLAGS_INIT "${_avr_flags}")
set(CMAKE_CXX_FLAGS_INIT "${_avr_flags} -fno-exceptions -fno-rtti -fno-threadsafe-statics")
set(CMAKE_EXE_LINKER_FLAGS_INIT "-mmcu=${AVR_MCU} -Wl,--gc-sections")
# -mcall-prologues, -mrelax: shared register save/restore, short calls (~300 bytes);
# -fno-split-wide-types: avr-gcc 5.4 otherwise bloats 32-bit arithmetic (~3 KB on this image).
# -mstrict-X, -fno-move-loop-invariants, -fno-tree-ter: fewer 32-bit values kept live across
# statements and loops on an 8-bit machine with 32 registers, so fewer spills and reloads: -380
# bytes together, and the worst control and main-loop passes no slower (measured in simavr over
# homing, MOVE_TO, a job and jogs). -fno-tree-loop-optimize would save ~90 bytes more but makes
# the main-loop pass ~2000 cycles slower. -fno-jump-tables: the switches as compare chains, -26
# bytes.
set(_avr_size_flags "-Os -flto -mcall-prologues -mrelax -fno-split-wide-types -mstrict-X \
-fno-move-loop-invariants -fno-tree-ter -fno-jump-tables")
set(CMAKE_C_FLAGS_MINSIZEREL_INIT "${_avr_size_flags}")
set(CMAKE_CXX_FLAGS_MINSIZEREL_INIT "${_avr_size_flags}")
set(CMAKE_EXE_LINKER_FLAGS_MINSIZEREL_INIT "${_avr_size_flags}")
