#include "autoseal/cobs.h"

namespace autoseal {

size_t cobs_encode(const uint8_t* in, size_t size, uint8_t* out, size_t out_capacity) {
  if (out_capacity < cobs_max_encoded_size(size)) {
    return 0;
  }
  size_t code_pos = 0;
  size_t out_pos = 1;
  uint8_t code = 1;
  for (size_t i = 0; i < size; ++i) {
    if (in[i] == 0) {
      out[code_pos] = code;
      code_pos = out_pos++;
      code = 1;
      continue;
    }
    out[out_pos++] = in[i];
    ++code;
    if (code == 0xFF && i + 1 < size) {
      // A full block of 254 bytes ends without an implied zero; a new block starts only if
      // more data follows.
      out[code_pos] = code;
      code_pos = out_pos++;
      code = 1;
    }
  }
  out[code_pos] = code;
  return out_pos;
}

long cobs_decode(const uint8_t* in, size_t size, uint8_t* out, size_t out_capacity) {
  size_t in_pos = 0;
  size_t out_pos = 0;
  while (in_pos < size) {
    const uint8_t code = in[in_pos++];
    if (code == 0) {
      return -1;
    }
    for (uint8_t i = 1; i < code; ++i) {
      if (in_pos >= size || in[in_pos] == 0 || out_pos >= out_capacity) {
        return -1;
      }
      out[out_pos++] = in[in_pos++];
    }
    if (code != 0xFF && in_pos < size) {
      if (out_pos >= out_capacity) {
        return -1;
      }
      out[out_pos++] = 0;
    }
  }
  return static_cast<long>(out_pos);
}

}  // namespace autoseal
