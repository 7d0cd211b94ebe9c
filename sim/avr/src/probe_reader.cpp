// The probe reader: the image's probe block (firmware/boards/mega2560/probe.h) read through
// simavr's data space, whether the image has booted, its missed control periods, and each
// executed code's record turned into a core::CodeDone for the code-done callback. Not the wire:
// the controller's replies reach the host through the UART queues.
#include "atmega2560.h"
#include "autoseal/byte_order.h"
#include "probe.h"

namespace autoseal::sim {

namespace {

// The probe's fields are little-endian, as the protocol's: common/'s reader decodes both.
int32_t read_i32(const uint8_t* p) { return ByteReader(p, 4).i32(); }
uint16_t read_u16(const uint8_t* p) { return ByteReader(p, 2).u16(); }

}  // namespace

bool AvrMachine::booted() const {
  const uint8_t* p = avr_->data + probe_address_ + pins::kProbeMagic;
  return read_u16(p) == pins::kProbeMagicValue;
}

uint32_t AvrMachine::probe_u32(size_t offset) const {
  return static_cast<uint32_t>(read_i32(avr_->data + probe_address_ + offset));
}

void AvrMachine::poll_probe() {
  if (!booted()) return;
  const uint8_t* probe = avr_->data + probe_address_;
  if (!probe_live_) {
    probe_live_ = true;
    probe_seen_ = probe[pins::kProbeWriteCount];
  }
  cost_.missed_ticks = read_u16(probe + pins::kProbeMissedTicks);
  const uint8_t written = probe[pins::kProbeWriteCount];
  while (probe_seen_ != written) {
    const uint8_t* record = probe + pins::kProbeRing +
                            (probe_seen_ % pins::kProbeRecords) * pins::kProbeRecordSize;
    core::CodeDone done{};
    done.index = static_cast<uint32_t>(read_i32(record + pins::kProbeRecordIndex));
    done.code = direction_code_from_value(record[pins::kProbeRecordCode] % kDirectionCodeCount);
    done.target.x = read_i32(record + pins::kProbeRecordTargetX);
    done.target.y = read_i32(record + pins::kProbeRecordTargetY);
    done.measured_x = read_i32(record + pins::kProbeRecordMeasuredX);
    done.measured_y = read_i32(record + pins::kProbeRecordMeasuredY);
    done.tick = static_cast<uint32_t>(elapsed_ms_);
    ++probe_seen_;
    if (code_done_) code_done_(done);
  }
}

}  // namespace autoseal::sim
