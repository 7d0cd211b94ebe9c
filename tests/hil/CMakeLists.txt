# tests/hil: the real firmware image (built here with the same toolchain file and flags as the
# `firmware` preset) running in simavr against the plant model. Needs sim/avr (simavr + libelf).

# docs/wiring.md's pin map against the board's pins.h (text only: no simavr needed).
add_executable(wiring_doc_tests wiring_doc_test.cpp)
target_link_libraries(wiring_doc_tests PRIVATE GTest::gtest_main)
target_compile_definitions(wiring_doc_tests PRIVATE
  AUTOSEAL_PINS_H="${PROJECT_SOURCE_DIR}/firmware/boards/mega2560/pins.h"
  AUTOSEAL_WIRING_DOC="${PROJECT_SOURCE_DIR}/docs/wiring.md")
autoseal_warnings(wiring_doc_tests)
gtest_discover_tests(wiring_doc_tests)

if(NOT TARGET autoseal_avr_machine)
  message(STATUS "tests/hil skipped: no autoseal_avr_machine (simavr or libelf missing)")
  return()
endif()
include(ExternalProject)
find_program(AVR_GXX avr-g++ REQUIRED)
set(SEALFW_IMAGE_DIR ${CMAKE_BINARY_DIR}/firmware-image)
set(SEALFW_ELF ${SEALFW_IMAGE_DIR}/sealfw.elf)
# Where flash_hil_test's sealsim puts its pty (--link): the image build's `flash` target port.
set(SEALFW_FLASH_PORT ${CMAKE_BINARY_DIR}/flash-test-port)
# An image built as the firmware preset builds it, in DIR, with more cache settings after DIR.
function(add_sealfw_image target dir)
  ExternalProject_Add(${target}
    SOURCE_DIR ${PROJECT_SOURCE_DIR}
    BINARY_DIR ${dir}
    CMAKE_ARGS -DCMAKE_TOOLCHAIN_FILE=${PROJECT_SOURCE_DIR}/cmake/avr-gcc.cmake
               -DCMAKE_BUILD_TYPE=MinSizeRel -DAUTOSEAL_WERROR=${AUTOSEAL_WERROR} ${ARGN}
    BUILD_ALWAYS ON
    INSTALL_COMMAND ""
    BUILD_BYPRODUCTS ${dir}/sealfw.elf)
endfunction()
add_sealfw_image(sealfw_image ${SEALFW_IMAGE_DIR} -DAVRDUDE_PORT=${SEALFW_FLASH_PORT})


add_executable(hil_tests avr_machine_test.cpp firmware_hil_test.cpp board_hil_test.cpp
  machine_hil_test.cpp settings_hil_test.cpp)
target_link_libraries(hil_tests PRIVATE autoseal_avr_machine autoseal_test_host GTest::gtest_main)
target_compile_definitions(hil_tests PRIVATE SEALFW_ELF="${SEALFW_ELF}")
add_dependencies(hil_tests sealfw_image)
autoseal_warnings(hil_tests)
gtest_discover_tests(hil_tests DISCOVERY_TIMEOUT 30 PROPERTIES TIMEOUT 300 LABELS hil)

# The Mega 2560's stk500v2 bootloader (Debian's arduino-core-avr, scripts/bootstrap installs it):
# the chip starts in it, and avrdude flashes through it.
find_file(MEGA2560_BOOTLOADER stk500boot_v2_mega2560.hex
  PATHS /usr/share/arduino/hardware/arduino/avr/bootloaders/stk500v2 NO_DEFAULT_PATH REQUIRED)
add_executable(hil_bootloader_tests bootloader_hil_test.cpp)
target_link_libraries(hil_bootloader_tests PRIVATE autoseal_avr_machine GTest::gtest_main)
target_compile_definitions(hil_bootloader_tests PRIVATE SEALFW_ELF="${SEALFW_ELF}"
  MEGA2560_BOOTLOADER="${MEGA2560_BOOTLOADER}")
add_dependencies(hil_bootloader_tests sealfw_image)
autoseal_warnings(hil_bootloader_tests)
gtest_discover_tests(hil_bootloader_tests DISCOVERY_TIMEOUT 30 PROPERTIES TIMEOUT 300 LABELS hil)

# The project's `flash` target (avrdude) against sealsim --bootloader over a real pty, and an
# older build (another version in HELLO) for the board to hold before the flash.
set(SEALFW_OLDER_VERSION 0.1.9)
set(SEALFW_OLDER_ELF ${CMAKE_BINARY_DIR}/firmware-image-older/sealfw.elf)
add_sealfw_image(sealfw_image_older ${CMAKE_BINARY_DIR}/firmware-image-older
  -DAUTOSEAL_FIRMWARE_VERSION=${SEALFW_OLDER_VERSION})
if(TARGET sealsim AND TARGET sealsend)
  find_package(nlohmann_json REQUIRED)
  find_program(AVRDUDE_PROGRAM avrdude REQUIRED)
  add_executable(hil_flash_tests flash_hil_test.cpp)
  target_include_directories(hil_flash_tests PRIVATE ${PROJECT_SOURCE_DIR}/tests/sender)
  target_link_libraries(hil_flash_tests PRIVATE nlohmann_json::nlohmann_json GTest::gtest_main)
  target_compile_definitions(hil_flash_tests PRIVATE SEALFW_ELF="${SEALFW_ELF}"
    SEALFW_OLDER_ELF="${SEALFW_OLDER_ELF}" SEALFW_OLDER_VERSION="${SEALFW_OLDER_VERSION}"
    SEALFW_VERSION="${AUTOSEAL_FIRMWARE_VERSION}" SEALSEND_PATH="$<TARGET_FILE:sealsend>"
    SEALFW_IMAGE_DIR="${SEALFW_IMAGE_DIR}" SEALFW_FLASH_PORT="${SEALFW_FLASH_PORT}"
    MEGA2560_BOOTLOADER="${MEGA2560_BOOTLOADER}" SEALSIM_PATH="$<TARGET_FILE:sealsim>"
    CMAKE_COMMAND_PATH="${CMAKE_COMMAND}")
  add_dependencies(hil_flash_tests sealsim sealsend sealfw_image sealfw_image_older)
  autoseal_warnings(hil_flash_tests)
  gtest_discover_tests(hil_flash_tests DISCOVERY_TIMEOUT 30 PROPERTIES TIMEOUT 300 LABELS hil
    RESOURCE_LOCK sealfw_flash_port ENVIRONMENT ${AUTOSEAL_TEST_STATE_HOME})
endif()

# The sealsend program against `sealsim --firmware sealfw.elf` over a real pty.
if(TARGET sealsend AND TARGET sealsim)
  find_package(nlohmann_json REQUIRED)
  add_executable(hil_sealsend_tests sealsend_hil_test.cpp)
  # process.h: the sender tests' child-process helper (kill and reap on every path), reused.
  target_include_directories(hil_sealsend_tests PRIVATE ${PROJECT_SOURCE_DIR}/tests/sender)
  # autoseal_core: the controller's defaults (max_codes_ahead) the tests reason with.
  target_link_libraries(hil_sealsend_tests PRIVATE autoseal_core nlohmann_json::nlohmann_json GTest::gtest_main)
  target_compile_definitions(hil_sealsend_tests PRIVATE SEALFW_ELF="${SEALFW_ELF}"
    SEALSEND_PATH="$<TARGET_FILE:sealsend>" SEALSIM_PATH="$<TARGET_FILE:sealsim>")
  add_dependencies(hil_sealsend_tests sealsend sealsim sealfw_image)
  autoseal_warnings(hil_sealsend_tests)
  gtest_discover_tests(hil_sealsend_tests DISCOVERY_TIMEOUT 30 PROPERTIES TIMEOUT 600 LABELS hil
    ENVIRONMENT ${AUTOSEAL_TEST_STATE_HOME})
endif()

# The firmware's figures for CI (scripts/test runs it); a bench, not a test.
add_executable(hil_figures hil_figures.cpp)
target_link_libraries(hil_figures PRIVATE autoseal_avr_machine autoseal_test_host autoseal_bead)
target_compile_definitions(hil_figures PRIVATE SEALFW_ELF="${SEALFW_ELF}")
add_dependencies(hil_figures sealfw_image)
autoseal_warnings(hil_figures)

# sealsim --firmware --eeprom: the chip's EEPROM kept in a file across sealsim runs (the same
# test as tests/integration's, on the image).
if(TARGET sealsim)
  add_executable(hil_sealsim_settings_tests ${PROJECT_SOURCE_DIR}/tests/integration/sealsim_settings_test.cpp)
  target_include_directories(hil_sealsim_settings_tests PRIVATE ${PROJECT_SOURCE_DIR}/tests/sender)
  target_link_libraries(hil_sealsim_settings_tests PRIVATE autoseal_test_host GTest::gtest_main)
  target_compile_definitions(hil_sealsim_settings_tests PRIVATE SEALFW_ELF="${SEALFW_ELF}"
    SEALSIM_PATH="$<TARGET_FILE:sealsim>")
  add_dependencies(hil_sealsim_settings_tests sealsim sealfw_image)
  autoseal_warnings(hil_sealsim_settings_tests)
  gtest_discover_tests(hil_sealsim_settings_tests DISCOVERY_TIMEOUT 30 PROPERTIES TIMEOUT 120 LABELS hil)
endif()
