# sim/avr: the real firmware image in simavr, wired to the plant (hardware in the loop), and its
# adapter to sealsim's Machine interface. Added by sim/CMakeLists.txt once simavr and libelf are
# found (PkgConfig::SIMAVR, PkgConfig::LIBELF).
add_library(autoseal_avr_machine STATIC
  src/avr_machine.cpp
  src/elf_symbols.cpp
  src/intel_hex.cpp
  src/firmware_cost.cpp
  src/firmware_machine.cpp
  src/plant_wiring.cpp
  src/probe_reader.cpp
)
target_include_directories(autoseal_avr_machine PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include
  PRIVATE ${PROJECT_SOURCE_DIR}/firmware/boards/mega2560)
target_link_libraries(autoseal_avr_machine PUBLIC autoseal_sim autoseal_core autoseal_plant
  PRIVATE PkgConfig::SIMAVR PkgConfig::LIBELF)
autoseal_warnings(autoseal_avr_machine)
