// COBS (Consistent Overhead Byte Stuffing, Cheshire and Baker): the byte stuffing that lets 0x00
// delimit frames on the serial line. Encode into a caller's buffer; decode a whole frame in one go.
// The streaming, byte-at-a-time decoder for the wire lives in frame.h.
#ifndef AUTOSEAL_COBS_H
#define AUTOSEAL_COBS_H

#include <stddef.h>
#include <stdint.h>

namespace autoseal {

// Worst-case encoded size of n bytes, without the 0x00 delimiter.
// (No division for the short frames of this protocol: it costs ~200 cycles on the AVR.)
constexpr size_t cobs_max_encoded_size(size_t n) { return n + 1 + (n < 254 ? 0 : n / 254); }

// Encodes `size` bytes of `in` into `out` (capacity `out_capacity`), without a delimiter.
// Returns the encoded length, or 0 if `out` is too small. The output never contains 0x00.
size_t cobs_encode(const uint8_t* in, size_t size, uint8_t* out, size_t out_capacity);

// Decodes one COBS block (no delimiter in it). Returns the decoded length, or -1 when the input
// holds a 0x00, a code byte runs past the end, or `out` is too small.
long cobs_decode(const uint8_t* in, size_t size, uint8_t* out, size_t out_capacity);

}  // namespace autoseal

#endif  // AUTOSEAL_COBS_H
