// sealsim --firmware: the real sealfw.elf in simavr (AvrMachine) behind sealsim's Machine
// interface. The controller's state comes from its own replies on the wire (WireMonitor).
#pragma once

#include <cstdint>
#include <memory>
#include <string>

#include "autoseal/sim/machine.h"
#include "autoseal/sim/plant.h"

namespace autoseal::sim {

// Throws std::runtime_error naming the file when it is missing or not a sealfw image.
std::unique_ptr<Machine> make_firmware_machine(const std::string& elf_path, const PlantParams& plant,
                                               uint32_t baud);

}  // namespace autoseal::sim
