// Decodes arbitrary bodies as every message type: no out-of-bounds access or undefined
// behaviour, a body that decodes must re-encode to the same bytes, and a fixed-size message
// decodes only from a body of the size messages.h gives it.
#include <stddef.h>
#include <stdint.h>
#include <string.h>

#include "autoseal/messages.h"

namespace {

// The body size messages.h gives a message type; CODES varies (SIZE_MAX: not checked).
size_t fixed_size(const autoseal::StartMsg*) { return autoseal::kStartBodySize; }
size_t fixed_size(const autoseal::HelloMsg*) { return autoseal::kHelloBodySize; }
size_t fixed_size(const autoseal::AckMsg*) { return autoseal::kAckBodySize; }
size_t fixed_size(const autoseal::NakMsg*) { return autoseal::kNakBodySize; }
size_t fixed_size(const autoseal::StatusMsg*) { return autoseal::kStatusBodySize; }
size_t fixed_size(const autoseal::HomeMsg*) { return autoseal::kHomeBodySize; }
size_t fixed_size(const autoseal::MoveToMsg*) { return autoseal::kMoveToBodySize; }
size_t fixed_size(const autoseal::JogMsg*) { return autoseal::kJogBodySize; }
size_t fixed_size(const autoseal::GetSettingMsg*) { return autoseal::kGetSettingBodySize; }
size_t fixed_size(const autoseal::SetSettingMsg*) { return autoseal::kSetSettingBodySize; }
size_t fixed_size(const autoseal::SettingMsg*) { return autoseal::kSettingBodySize; }
size_t fixed_size(const autoseal::CodesMsg*) { return SIZE_MAX; }
size_t fixed_size(const void*) { return autoseal::kEmptyBodySize; }

template <typename M>
void check(const uint8_t* body, size_t size) {
  M message;
  memset(&message, 0xA5, sizeof message);
  if (autoseal::decode_message(static_cast<uint8_t>(M::kType), body, size, &message) !=
      autoseal::DecodeResult::kOk) {
    return;
  }
  const size_t expected = fixed_size(static_cast<const M*>(nullptr));
  if (expected != SIZE_MAX && size != expected) {
    __builtin_trap();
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
  switch (data[0] % 20) {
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
    case 12: check<autoseal::HomeMsg>(body, body_size); break;
    case 13: check<autoseal::MoveToMsg>(body, body_size); break;
    case 14: check<autoseal::JogMsg>(body, body_size); break;
    case 15: check<autoseal::GetSettingMsg>(body, body_size); break;
    case 16: check<autoseal::SetSettingMsg>(body, body_size); break;
    case 17: check<autoseal::SaveSettingsMsg>(body, body_size); break;
    case 18: check<autoseal::SettingMsg>(body, body_size); break;
    default: check<autoseal::StatusMsg>(body, body_size); break;
  }
  return 0;
}
