// The protocol frame: [type][seq][len][body: len bytes][CRC-16/IBM-3740, little-endian], COBS
// encoded and ended by one 0x00. FrameDecoder takes the wire one byte at a time (as the firmware's
// main loop drains its interrupt-fed ring buffer); encode_frame writes into a caller's buffer.
// Byte-level examples: docs/protocol.md.
#ifndef AUTOSEAL_FRAME_H
#define AUTOSEAL_FRAME_H

#include <stddef.h>
#include <stdint.h>

#include "autoseal/cobs.h"
#include "autoseal/crc16.h"

namespace autoseal {

constexpr uint8_t kFrameDelimiter = 0x00;
constexpr size_t kFrameHeaderSize = 3;  // type, seq, len
constexpr size_t kFrameCrcSize = 2;
constexpr size_t kMaxBodySize = 128;
constexpr size_t kMinFrameSize = kFrameHeaderSize + kFrameCrcSize;
constexpr size_t kMaxFrameSize = kFrameHeaderSize + kMaxBodySize + kFrameCrcSize;
// Largest frame on the wire: COBS of kMaxFrameSize plus the delimiter.
constexpr size_t kMaxWireFrameSize = cobs_max_encoded_size(kMaxFrameSize) + 1;

// Writes one whole frame, COBS and the trailing delimiter included, into `out`. Returns the
// number of bytes written, or 0 when body_size > kMaxBodySize or `out` is too small.
size_t encode_frame(uint8_t type, uint8_t seq, const uint8_t* body, size_t body_size, uint8_t* out,
                    size_t out_capacity);

enum class FrameStatus : uint8_t {
  kPending,   // no complete frame yet
  kFrame,     // a valid frame is ready: type(), seq(), body()
  kBadCobs,   // a code byte promised more bytes than arrived before the delimiter
  kTooLong,   // more than kMaxFrameSize decoded bytes: the rest up to the delimiter was dropped
  kTooShort,  // fewer than kMinFrameSize bytes
  kBadLength, // the len byte disagrees with the frame's size
  kBadCrc,
};

// A frame's decoded bytes: FrameDecoder's buffer, the owner's (see FrameDecoderCore).
struct FrameBuffer {
  uint8_t bytes[kMaxFrameSize];
};

// Streaming decoder into a fixed buffer of kMaxFrameSize bytes; it can never write past it.
// Garbage resynchronises at the next 0x00. The CRC is computed as the bytes come, so no call
// costs more than a few hundred AVR cycles. Not for interrupt context: call from the main loop.
// FrameDecoderCore decodes into a buffer its owner keeps (the firmware's controller, initialized
// at compile time, keeps it out of its initial image in flash); FrameDecoder has its own.
class FrameDecoderCore {
 public:
  explicit constexpr FrameDecoderCore(FrameBuffer& buffer) : buffer_(buffer.bytes) {}
  FrameDecoderCore(const FrameDecoderCore&) = delete;
  FrameDecoderCore& operator=(const FrameDecoderCore&) = delete;

  // Feeds one wire byte. A result other than kPending is reported once, at the delimiter; empty
  // frames (0x00 0x00) are ignored, so a sender may flush with a lone delimiter.
  FrameStatus push(uint8_t byte);

  // Valid after push() returned kFrame, until the next push().
  uint8_t type() const { return buffer_[0]; }
  uint8_t seq() const { return buffer_[1]; }
  const uint8_t* body() const { return buffer_ + kFrameHeaderSize; }
  size_t body_size() const { return buffer_[2]; }

  // Drops any partial frame (e.g. after a port reopen).
  void reset();

 private:
  FrameStatus finish();
  bool append(uint8_t byte);

  uint8_t* buffer_;
  size_t size_ = 0;        // decoded bytes so far
  uint16_t crc_ = kCrc16Init;  // CRC of the decoded bytes but the last two (the CRC itself, if last)
  uint8_t code_ = 0;       // code byte of the current COBS block
  uint8_t remaining_ = 0;  // data bytes left in the current COBS block
  bool zero_pending_ = false;  // the block just ended implies a 0x00 if more data follows
  bool started_ = false;       // any byte since the last delimiter
  bool overflow_ = false;
};

// The decoder with a buffer of its own.
class FrameDecoder : private FrameBuffer, public FrameDecoderCore {
 public:
  FrameDecoder() : FrameBuffer(), FrameDecoderCore(static_cast<FrameBuffer&>(*this)) {}
};

}  // namespace autoseal

#endif  // AUTOSEAL_FRAME_H
