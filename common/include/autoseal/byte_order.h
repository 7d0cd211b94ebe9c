// Bounds-checked little-endian field writer and reader for message bodies. Every multi-byte field
// of the protocol is little-endian (as the ATmega2560 and x86 store them).
#ifndef AUTOSEAL_BYTE_ORDER_H
#define AUTOSEAL_BYTE_ORDER_H

#include <stddef.h>
#include <stdint.h>
#include <string.h>

namespace autoseal {

// Writes fields into a fixed buffer; once a write would overflow, ok() stays false and nothing
// more is written.
class ByteWriter {
 public:
  ByteWriter(uint8_t* buffer, size_t capacity) : buffer_(buffer), capacity_(capacity) {}

  void u8(uint8_t v) {
    if (!reserve(1)) return;
    buffer_[size_++] = v;
  }
  void u16(uint16_t v) {
    if (!reserve(2)) return;
    buffer_[size_++] = static_cast<uint8_t>(v);
    buffer_[size_++] = static_cast<uint8_t>(v >> 8);
  }
  void u32(uint32_t v) {
    if (!reserve(4)) return;
    // Constant shifts: a shift by a variable is a bit-by-bit loop on the AVR.
    buffer_[size_++] = static_cast<uint8_t>(v);
    buffer_[size_++] = static_cast<uint8_t>(v >> 8);
    buffer_[size_++] = static_cast<uint8_t>(v >> 16);
    buffer_[size_++] = static_cast<uint8_t>(v >> 24);
  }
  void i32(int32_t v) { u32(static_cast<uint32_t>(v)); }
  // `n` bytes as they are (a body whose in-memory layout is its wire layout: messages.cpp).
  void bytes(const void* data, size_t n) {
    if (!reserve(n)) return;
    memcpy(buffer_ + size_, data, n);
    size_ += n;
  }

  bool ok() const { return ok_; }
  size_t size() const { return size_; }

 private:
  bool reserve(size_t n) {
    if (!ok_ || capacity_ - size_ < n) {
      ok_ = false;
      return false;
    }
    return true;
  }

  uint8_t* buffer_;
  size_t capacity_;
  size_t size_ = 0;
  bool ok_ = true;
};

// Reads fields from a body; a read past the end yields 0 and makes ok() false for good.
class ByteReader {
 public:
  ByteReader(const uint8_t* data, size_t size) : data_(data), size_(size) {}

  uint8_t u8() {
    if (!take(1)) return 0;
    return data_[pos_++];
  }
  uint16_t u16() {
    if (!take(2)) return 0;
    uint16_t v = static_cast<uint16_t>(data_[pos_] | (data_[pos_ + 1] << 8));
    pos_ += 2;
    return v;
  }
  uint32_t u32() {
    if (!take(4)) return 0;
    const uint8_t* p = data_ + pos_;
    const uint32_t v = static_cast<uint32_t>(p[0]) | static_cast<uint32_t>(p[1]) << 8 |
                       static_cast<uint32_t>(p[2]) << 16 | static_cast<uint32_t>(p[3]) << 24;
    pos_ += 4;
    return v;
  }
  int32_t i32() { return static_cast<int32_t>(u32()); }

  const uint8_t* here() const { return data_ + pos_; }
  size_t remaining() const { return size_ - pos_; }
  bool skip(size_t n) {
    if (!take(n)) return false;
    pos_ += n;
    return true;
  }
  bool ok() const { return ok_; }
  // True when every byte was read and no read failed: the body had exactly the expected length.
  bool done() const { return ok_ && pos_ == size_; }

 private:
  bool take(size_t n) {
    if (!ok_ || size_ - pos_ < n) {
      ok_ = false;
      return false;
    }
    return true;
  }

  const uint8_t* data_;
  size_t size_;
  size_t pos_ = 0;
  bool ok_ = true;
};

}  // namespace autoseal

#endif  // AUTOSEAL_BYTE_ORDER_H
