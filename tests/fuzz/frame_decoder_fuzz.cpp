// Feeds arbitrary wire bytes to FrameDecoder one at a time: it must never read or write out of
// bounds, and every frame it accepts must re-encode to a frame that decodes to the same content.
#include <stddef.h>
#include <stdint.h>
#include <string.h>

#include "autoseal/frame.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  autoseal::FrameDecoder decoder;
  for (size_t i = 0; i < size; ++i) {
    if (decoder.push(data[i]) != autoseal::FrameStatus::kFrame) {
      continue;
    }
    uint8_t body[autoseal::kMaxBodySize];
    const size_t body_size = decoder.body_size();
    if (body_size > autoseal::kMaxBodySize) __builtin_trap();
    memcpy(body, decoder.body(), body_size);
    uint8_t wire[autoseal::kMaxWireFrameSize];
    const size_t n = autoseal::encode_frame(decoder.type(), decoder.seq(), body, body_size, wire,
                                            sizeof wire);
    if (n == 0) __builtin_trap();
    autoseal::FrameDecoder again;
    autoseal::FrameStatus last = autoseal::FrameStatus::kPending;
    for (size_t j = 0; j < n; ++j) last = again.push(wire[j]);
    if (last != autoseal::FrameStatus::kFrame || again.body_size() != body_size ||
        memcmp(again.body(), body, body_size) != 0) {
      __builtin_trap();
    }
  }
  return 0;
}
