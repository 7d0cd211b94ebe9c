# sim/avr: the real firmware image in simavr, wired to the plant (hardware in the loop).
find_package(PkgConfig REQUIRED)
pkg_check_modules(SIMAVR REQUIRED IMPORTED_TARGET simavr)
pkg_check_modules(LIBELF REQUIRED IMPORTED_TARGET libelf)

add_library(autoseal_avr_machine STATIC src/avr_machine.cpp)
target_include_directories(autoseal_avr_machine PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include
  PRIVATE ${PROJECT_SOURCE_DIR}/firmware/boards/mega2560)
target_link_libraries(autoseal_avr_machine PUBLIC autoseal_core autoseal_plant
  PRIVATE PkgConfig::SIMAVR PkgConfig::LIBELF)
autoseal_warnings(autoseal_avr_machine)
