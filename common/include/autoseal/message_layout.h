// Which messages' bodies are their structs' bytes: fields in wire order, no padding,
// little-endian (the AVR: 1-byte alignment). Checked at compile time from every field's offset
// and size; messages.cpp then reads and writes such a body in one copy, the controller sends such
// a reply straight from its struct, and the rest go field by field. The same bytes either way.
#ifndef AUTOSEAL_MESSAGE_LAYOUT_H
#define AUTOSEAL_MESSAGE_LAYOUT_H

#include <stddef.h>

#include "autoseal/messages.h"

namespace autoseal {

// false unless a specialization below says otherwise.
template <typename Message>
struct PackedBody {
  static constexpr bool value = false;
};

// True when a message's fields lie in memory exactly as on the wire: in wire order, no padding,
// little-endian. Then its body is one copy of the struct (the AVR: 1-byte alignment,
// little-endian), not a bounds-checked call per field (the host, whose alignment pads them:
// it writes field by field). Either way the bytes are the same.
constexpr bool packed_in_wire_order(const size_t* offsets, const size_t* sizes, size_t n,
                                    size_t struct_size, size_t body_size) {
#if defined(__BYTE_ORDER__) && __BYTE_ORDER__ == __ORDER_LITTLE_ENDIAN__
  size_t at = 0;
  for (size_t i = 0; i < n; ++i) {
    if (offsets[i] != at) return false;
    at += sizes[i];
  }
  return at == struct_size && at == body_size;
#else
  return false;  // big-endian: field by field
#endif
}

#define AUTOSEAL_FIELD_OFFSET(M, f) offsetof(M, f),
#define AUTOSEAL_FIELD_SIZE(M, f) sizeof(static_cast<const M*>(nullptr)->f),
// PackedBody<M>::value: the struct's bytes are its body (FIELDS: the wire order, messages.cpp).
#define AUTOSEAL_PACKED_LAYOUT(M, FIELDS, body_size)                                         \
  constexpr bool M##_packed() {                                                             \
    const size_t offsets[] = {FIELDS(AUTOSEAL_FIELD_OFFSET)};                               \
    const size_t sizes[] = {FIELDS(AUTOSEAL_FIELD_SIZE)};                                   \
    return packed_in_wire_order(offsets, sizes, sizeof offsets / sizeof offsets[0],         \
                                sizeof(M), body_size);                                      \
  }                                                                                         \
  template <>                                                                                \
  struct PackedBody<M> {                                                                    \
    static constexpr bool value = M##_packed();                                             \
  };

#define AUTOSEAL_START_FIELDS(X)                                            \
  X(StartMsg, first_index) X(StartMsg, end_index) X(StartMsg, start_x_steps) \
  X(StartMsg, start_y_steps)
AUTOSEAL_PACKED_LAYOUT(StartMsg, AUTOSEAL_START_FIELDS, kStartBodySize)

#define AUTOSEAL_MOVE_TO_FIELDS(X) \
  X(MoveToMsg, x_counts) X(MoveToMsg, y_counts) X(MoveToMsg, speed_um_s)
AUTOSEAL_PACKED_LAYOUT(MoveToMsg, AUTOSEAL_MOVE_TO_FIELDS, kMoveToBodySize)

#define AUTOSEAL_JOG_FIELDS(X) \
  X(JogMsg, dx_counts) X(JogMsg, dy_counts) X(JogMsg, speed_um_s) X(JogMsg, continuous)
AUTOSEAL_PACKED_LAYOUT(JogMsg, AUTOSEAL_JOG_FIELDS, kJogBodySize)

#define AUTOSEAL_HELLO_FIELDS(X)                                                               \
  X(HelloMsg, protocol_version) X(HelloMsg, firmware_major) X(HelloMsg, firmware_minor)        \
  X(HelloMsg, firmware_patch) X(HelloMsg, session_id) X(HelloMsg, queue_capacity)              \
  X(HelloMsg, counts_per_step) X(HelloMsg, step_um) X(HelloMsg, max_codes_per_frame)           \
  X(HelloMsg, reset_cause) X(HelloMsg, previous_session_id) X(HelloMsg, previous_done_index)   \
  X(HelloMsg, travel_x_mm) X(HelloMsg, travel_y_mm) X(HelloMsg, homing_seek_mm_s)              \
  X(HelloMsg, homing_feed_mm_s) X(HelloMsg, homing_pulloff_um) X(HelloMsg, settings_count)     \
  X(HelloMsg, settings_origin)
AUTOSEAL_PACKED_LAYOUT(HelloMsg, AUTOSEAL_HELLO_FIELDS, kHelloBodySize)

#define AUTOSEAL_SETTING_FIELDS(X) \
  X(SettingMsg, request_seq) X(SettingMsg, id) X(SettingMsg, settings_count) X(SettingMsg, value)
AUTOSEAL_PACKED_LAYOUT(SettingMsg, AUTOSEAL_SETTING_FIELDS, kSettingBodySize)

#define AUTOSEAL_ACK_FIELDS(X)                                                     \
  X(AckMsg, session_id) X(AckMsg, acked_seq) X(AckMsg, state) X(AckMsg, next_index) \
  X(AckMsg, done_index) X(AckMsg, credit)
AUTOSEAL_PACKED_LAYOUT(AckMsg, AUTOSEAL_ACK_FIELDS, kAckBodySize)

#define AUTOSEAL_NAK_FIELDS(X) \
  X(NakMsg, session_id) X(NakMsg, rejected_seq) X(NakMsg, reason) X(NakMsg, next_index)
AUTOSEAL_PACKED_LAYOUT(NakMsg, AUTOSEAL_NAK_FIELDS, kNakBodySize)

#define AUTOSEAL_STATUS_FIELDS(X)                                                               \
  X(StatusMsg, session_id) X(StatusMsg, state) X(StatusMsg, fault) X(StatusMsg, internal_fault) \
  X(StatusMsg, hold_reason) X(StatusMsg, done_index) X(StatusMsg, next_index)                   \
  X(StatusMsg, end_index) X(StatusMsg, position_x_steps) X(StatusMsg, position_y_steps)         \
  X(StatusMsg, encoder_x) X(StatusMsg, encoder_y) X(StatusMsg, queue_used)                      \
  X(StatusMsg, underruns) X(StatusMsg, link.frames_ok) X(StatusMsg, link.crc_errors)            \
  X(StatusMsg, link.framing_errors) X(StatusMsg, link.duplicates) X(StatusMsg, link.naks_sent)  \
  X(StatusMsg, link.uart_overruns) X(StatusMsg, link.uart_frame_errors)                         \
  X(StatusMsg, machine_x_counts) X(StatusMsg, machine_y_counts) X(StatusMsg, fault_detail)      \
  X(StatusMsg, inputs) X(StatusMsg, flags) X(StatusMsg, settings_origin) X(StatusMsg, job_end)
AUTOSEAL_PACKED_LAYOUT(StatusMsg, AUTOSEAL_STATUS_FIELDS, kStatusBodySize)

#undef AUTOSEAL_FIELD_OFFSET
#undef AUTOSEAL_FIELD_SIZE
#undef AUTOSEAL_PACKED_LAYOUT
#undef AUTOSEAL_START_FIELDS
#undef AUTOSEAL_MOVE_TO_FIELDS
#undef AUTOSEAL_JOG_FIELDS
#undef AUTOSEAL_HELLO_FIELDS
#undef AUTOSEAL_SETTING_FIELDS
#undef AUTOSEAL_ACK_FIELDS
#undef AUTOSEAL_NAK_FIELDS
#undef AUTOSEAL_STATUS_FIELDS

}  // namespace autoseal

#endif  // AUTOSEAL_MESSAGE_LAYOUT_H
