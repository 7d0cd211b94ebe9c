// The firmware's probe: a small block of RAM at the symbol `sealfw_probe` that the image keeps up
// to date for the hardware-in-the-loop harness (sim/avr), which reads it through simavr: the
// codes executed (for the trace) and lost control periods. It is part of the flashed image too
// (about 180 bytes of RAM), so the tested image is the shipped one.
// Plain C++14, no <avr/...>: the offsets below are the layout for both sides, little-endian.
#ifndef AUTOSEAL_BOARDS_MEGA2560_PROBE_H
#define AUTOSEAL_BOARDS_MEGA2560_PROBE_H

#include <stddef.h>
#include <stdint.h>

namespace autoseal {
namespace mega2560 {

constexpr const char* kProbeSymbol = "sealfw_probe";

// One executed code: index u32, code u8, target_x i32, target_y i32 (lattice steps from the job
// origin), measured_x i32, measured_y i32 (encoder counts from the job origin).
constexpr size_t kProbeRecordSize = 21;
constexpr size_t kProbeRecordIndex = 0;
constexpr size_t kProbeRecordCode = 4;
constexpr size_t kProbeRecordTargetX = 5;
constexpr size_t kProbeRecordTargetY = 9;
constexpr size_t kProbeRecordMeasuredX = 13;
constexpr size_t kProbeRecordMeasuredY = 17;
constexpr uint8_t kProbeRecords = 8;  // a ring; the harness polls far faster than codes complete

constexpr size_t kProbeMagic = 0;          // u16, kProbeMagicValue once the image has booted
constexpr size_t kProbeWriteCount = 2;     // u8, records written since boot (wraps)
constexpr size_t kProbeMissedTicks = 3;    // u16, control periods lost (the loop came too late)
constexpr size_t kProbeRing = 5;
constexpr size_t kProbeSize = kProbeRing + kProbeRecords * kProbeRecordSize;

// The main loop calls this function once a pass (extern "C", never inlined); it runs the control
// period when one is due and returns true then. The harness times it from entry to return.
constexpr const char* kControlPassSymbol = "sealfw_control_pass";
constexpr uint16_t kProbeMagicValue = 0x5EA1;

}  // namespace mega2560
}  // namespace autoseal

#endif  // AUTOSEAL_BOARDS_MEGA2560_PROBE_H
