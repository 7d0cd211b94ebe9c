# autoseal: photo -> sealant path -> robot. One build for the host tools and the ATmega2560 firmware.
cmake_minimum_required(VERSION 3.25)
project(autoseal VERSION 0.1.0 LANGUAGES C CXX)

option(AUTOSEAL_WERROR "Treat compiler warnings as errors" OFF)
option(AUTOSEAL_SANITIZE "Build host code with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
option(AUTOSEAL_FUZZ "Build only common/ and the libFuzzer targets (needs clang)" OFF)

list(APPEND CMAKE_MODULE_PATH ${CMAKE_CURRENT_SOURCE_DIR}/cmake)
include(AutosealWarnings)

if(CMAKE_SYSTEM_PROCESSOR STREQUAL "avr")
  set(AUTOSEAL_TARGET_AVR ON)
else()
  set(AUTOSEAL_TARGET_AVR OFF)
endif()

add_subdirectory(common)

if(AUTOSEAL_TARGET_AVR)
  add_subdirectory(firmware)
  return()
endif()

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)

if(AUTOSEAL_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=undefined)
  add_link_options(-fsanitize=address,undefined)
endif()

if(AUTOSEAL_FUZZ)
  add_subdirectory(tests/fuzz)
  return()
endif()

enable_testing()
find_package(GTest REQUIRED)
include(GoogleTest)

add_subdirectory(firmware)
foreach(part host sim)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${part}/CMakeLists.txt)
    add_subdirectory(${part})
  endif()
endforeach()
add_subdirectory(tests)
