// sealsim --firmware / --bootloader: the real sealfw.elf (or the Mega's bootloader) in simavr (AvrMachine) behind sealsim's Machine
// interface. The controller's state comes from its own replies on the wire (WireMonitor).
#pragma once

#include <cstdint>
#include <memory>
#include <string>

#include "autoseal/sim/avr_machine.h"
#include "autoseal/sim/machine.h"
#include "autoseal/sim/plant.h"

namespace autoseal::sim {

// Throws std::runtime_error naming the file when it is missing, not a sealfw image or not a
// bootloader.
std::unique_ptr<Machine> make_firmware_machine(const AvrBoard& board, const PlantParams& plant,
                                               uint32_t baud);

}  // namespace autoseal::sim
