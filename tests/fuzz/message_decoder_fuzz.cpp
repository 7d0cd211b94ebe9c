// Decodes arbitrary bodies as every message type: no out-of-bounds access or undefined
// behaviour, and a body that decodes must re-encode to the same bytes.
#include <stddef.h>
#include <stdint.h>
#include <string.h>

#include "autoseal/messages.h"

namespace {

template <typename M>
void check(const uint8_t* body, size_t size) {
  M message;
  memset(&message, 0xA5, sizeof message);
  if (autoseal::decode_message(static_cast<uint8_t>(M::kType), body, size, &message) !=
      autoseal::DecodeResult::kOk) {
    return;
  }
  uint8_t again[autoseal::kMaxBodySize];
  autoseal::ByteWriter writer(again, sizeof again);
  autoseal::write_body(message, writer);
  if (!writer.ok() || writer.size() != size || memcmp(again, body, size) != 0) {
    __builtin_trap();
  }
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  if (size == 0 || size - 1 > autoseal::kMaxBodySize) {
    return 0;
  }
  const uint8_t* body = data + 1;
  const size_t body_size = size - 1;
  switch (data[0] % 13) {
    case 0: check<autoseal::ConnectMsg>(body, body_size); break;
    case 1: check<autoseal::StartMsg>(body, body_size); break;
    case 2: check<autoseal::CodesMsg>(body, body_size); break;
    case 3: check<autoseal::PauseMsg>(body, body_size); break;
    case 4: check<autoseal::ResumeMsg>(body, body_size); break;
    case 5: check<autoseal::AbortMsg>(body, body_size); break;
    case 6: check<autoseal::HeartbeatMsg>(body, body_size); break;
    case 7: check<autoseal::ClearFaultMsg>(body, body_size); break;
    case 8: check<autoseal::GetStatusMsg>(body, body_size); break;
    case 9: check<autoseal::HelloMsg>(body, body_size); break;
    case 10: check<autoseal::AckMsg>(body, body_size); break;
    case 11: check<autoseal::NakMsg>(body, body_size); break;
    default: check<autoseal::StatusMsg>(body, body_size); break;
  }
  return 0;
}
