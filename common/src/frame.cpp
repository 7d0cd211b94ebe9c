#include "autoseal/frame.h"

#include "autoseal/crc16.h"

namespace autoseal {

size_t encode_frame(uint8_t type, uint8_t seq, const uint8_t* body, size_t body_size, uint8_t* out,
                    size_t out_capacity) {
  if (body_size > kMaxBodySize) {
    return 0;
  }
  uint8_t raw[kMaxFrameSize];
  raw[0] = type;
  raw[1] = seq;
  raw[2] = static_cast<uint8_t>(body_size);
  for (size_t i = 0; i < body_size; ++i) {
    raw[kFrameHeaderSize + i] = body[i];
  }
  const size_t crc_at = kFrameHeaderSize + body_size;
  const uint16_t crc = crc16(raw, crc_at);
  raw[crc_at] = static_cast<uint8_t>(crc);
  raw[crc_at + 1] = static_cast<uint8_t>(crc >> 8);
  const size_t raw_size = crc_at + kFrameCrcSize;
  if (out_capacity < cobs_max_encoded_size(raw_size) + 1) {
    return 0;
  }
  const size_t encoded = cobs_encode(raw, raw_size, out, out_capacity - 1);
  out[encoded] = kFrameDelimiter;
  return encoded + 1;
}

void FrameDecoderCore::reset() {
  size_ = 0;
  crc_ = kCrc16Init;
  code_ = 0;
  remaining_ = 0;
  zero_pending_ = false;
  started_ = false;
  overflow_ = false;
}

bool FrameDecoderCore::append(uint8_t byte) {
  if (size_ >= kMaxFrameSize) {
    overflow_ = true;
    return false;
  }
  // The CRC runs two bytes behind: the frame's last two bytes are its CRC, not covered by it.
  if (size_ >= kFrameCrcSize) {
    crc_ = crc16_update(crc_, buffer_[size_ - kFrameCrcSize]);
  }
  buffer_[size_++] = byte;
  return true;
}

FrameStatus FrameDecoderCore::push(uint8_t byte) {
  if (byte == kFrameDelimiter) {
    return finish();
  }
  started_ = true;
  if (overflow_) {
    return FrameStatus::kPending;
  }
  if (remaining_ == 0) {
    // A code byte: the previous block's implied zero is real now that more data follows.
    if (zero_pending_ && !append(0)) {
      return FrameStatus::kPending;
    }
    code_ = byte;
    remaining_ = static_cast<uint8_t>(byte - 1);
  } else {
    if (!append(byte)) {
      return FrameStatus::kPending;
    }
    --remaining_;
  }
  // A block of code 0xFF (254 data bytes) implies no zero after it; every shorter one does.
  zero_pending_ = (remaining_ == 0 && code_ != 0xFF);
  return FrameStatus::kPending;
}

FrameStatus FrameDecoderCore::finish() {
  const bool started = started_;
  const bool overflow = overflow_;
  const bool truncated = remaining_ != 0;
  const size_t size = size_;
  const uint16_t crc = crc_;
  reset();
  if (!started) {
    return FrameStatus::kPending;
  }
  if (overflow) {
    return FrameStatus::kTooLong;
  }
  if (truncated) {
    return FrameStatus::kBadCobs;
  }
  if (size < kMinFrameSize) {
    return FrameStatus::kTooShort;
  }
  if (buffer_[2] != size - kMinFrameSize) {
    return FrameStatus::kBadLength;
  }
  const size_t crc_at = size - kFrameCrcSize;
  const uint16_t received = static_cast<uint16_t>(buffer_[crc_at] | (buffer_[crc_at + 1] << 8));
  if (crc != received) {
    return FrameStatus::kBadCrc;
  }
  return FrameStatus::kFrame;
}

}  // namespace autoseal
