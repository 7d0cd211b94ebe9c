# tests/hil: the real firmware image (built here with the same toolchain file and flags as the
# `firmware` preset) running in simavr against the plant model.
include(ExternalProject)
find_program(AVR_GXX avr-g++ REQUIRED)
set(SEALFW_IMAGE_DIR ${CMAKE_BINARY_DIR}/firmware-image)
set(SEALFW_ELF ${SEALFW_IMAGE_DIR}/sealfw.elf)
ExternalProject_Add(sealfw_image
  SOURCE_DIR ${PROJECT_SOURCE_DIR}
  BINARY_DIR ${SEALFW_IMAGE_DIR}
  CMAKE_ARGS -DCMAKE_TOOLCHAIN_FILE=${PROJECT_SOURCE_DIR}/cmake/avr-gcc.cmake
             -DCMAKE_BUILD_TYPE=MinSizeRel -DAUTOSEAL_WERROR=${AUTOSEAL_WERROR}
  BUILD_ALWAYS ON
  INSTALL_COMMAND ""
  BUILD_BYPRODUCTS ${SEALFW_ELF})

if(NOT TARGET autoseal_avr_machine)
  add_subdirectory(${PROJECT_SOURCE_DIR}/sim/avr ${CMAKE_BINARY_DIR}/sim/avr)
endif()

add_executable(hil_tests avr_machine_test.cpp)
target_link_libraries(hil_tests PRIVATE autoseal_avr_machine autoseal_common GTest::gtest_main)
target_compile_definitions(hil_tests PRIVATE SEALFW_ELF="${SEALFW_ELF}")
add_dependencies(hil_tests sealfw_image)
autoseal_warnings(hil_tests)
gtest_discover_tests(hil_tests DISCOVERY_TIMEOUT 30 PROPERTIES TIMEOUT 600)
