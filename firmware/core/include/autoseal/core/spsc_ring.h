// Fixed-size single-producer/single-consumer byte ring between an interrupt handler and the main
// loop (UART RX: the ISR produces, the main loop consumes; UART TX: the other way round).
//
// Critical-section policy: none is needed and none is taken. Each index is one byte, written by
// exactly one side (head_ by the producer, tail_ by the consumer) and read by the other with an
// acquire load; the data byte is stored before head_ is released (and read before tail_ is
// released), so a reader never sees a slot that is not filled yet. One-byte loads and stores are
// atomic on the AVR, and the __atomic builtins make the same code correct for two host threads.
// push() may run in interrupt context only when the ISR is the producer; pop() likewise.
#ifndef AUTOSEAL_CORE_SPSC_RING_H
#define AUTOSEAL_CORE_SPSC_RING_H

#include <stddef.h>
#include <stdint.h>

namespace autoseal {
namespace core {

// Holds up to Size - 1 bytes; Size is a power of two no larger than 256.
template <uint16_t Size>
class SpscRing {
  static_assert(Size >= 2 && Size <= 256 && (Size & (Size - 1)) == 0,
                "ring size must be a power of two in 2..256");
  static constexpr uint8_t kMask = static_cast<uint8_t>(Size - 1);

 public:
  static constexpr uint16_t kCapacity = Size - 1;

  // Producer side. False (and the byte is dropped) when the ring is full.
  bool push(uint8_t byte) {
    const uint8_t head = __atomic_load_n(&head_, __ATOMIC_RELAXED);
    const uint8_t next = static_cast<uint8_t>((head + 1) & kMask);
    if (next == __atomic_load_n(&tail_, __ATOMIC_ACQUIRE)) {
      return false;
    }
    buffer_[head] = byte;
    __atomic_store_n(&head_, next, __ATOMIC_RELEASE);
    return true;
  }

  // Producer side: all `size` bytes, published at once, or none (false) when they do not fit.
  // One index load and store for the whole run instead of one each per byte.
  bool push(const uint8_t* data, uint16_t size) {
    uint8_t head = __atomic_load_n(&head_, __ATOMIC_RELAXED);
    const uint8_t tail = __atomic_load_n(&tail_, __ATOMIC_ACQUIRE);
    if (size > static_cast<uint16_t>(kCapacity - ((head - tail) & kMask))) {
      return false;
    }
    for (uint16_t i = 0; i < size; ++i) {
      buffer_[head] = data[i];
      head = static_cast<uint8_t>((head + 1) & kMask);
    }
    __atomic_store_n(&head_, head, __ATOMIC_RELEASE);
    return true;
  }

  // Consumer side. False when the ring is empty.
  bool pop(uint8_t* byte) {
    const uint8_t tail = __atomic_load_n(&tail_, __ATOMIC_RELAXED);
    if (tail == __atomic_load_n(&head_, __ATOMIC_ACQUIRE)) {
      return false;
    }
    *byte = buffer_[tail];
    __atomic_store_n(&tail_, static_cast<uint8_t>((tail + 1) & kMask), __ATOMIC_RELEASE);
    return true;
  }

  // Either side; a snapshot that the other side may change right after.
  uint16_t size() const {
    const uint8_t head = __atomic_load_n(&head_, __ATOMIC_ACQUIRE);
    const uint8_t tail = __atomic_load_n(&tail_, __ATOMIC_ACQUIRE);
    return static_cast<uint16_t>((head - tail) & kMask);
  }
  __attribute__((noinline)) uint16_t free_space() const { return static_cast<uint16_t>(kCapacity - size()); }
  bool empty() const { return size() == 0; }

  // Consumer side only, with the producer quiet (e.g. at boot).
  void clear() { __atomic_store_n(&tail_, __atomic_load_n(&head_, __ATOMIC_ACQUIRE), __ATOMIC_RELEASE); }

 private:
  uint8_t buffer_[Size] = {};
  uint8_t head_ = 0;
  uint8_t tail_ = 0;
};

}  // namespace core
}  // namespace autoseal

#endif  // AUTOSEAL_CORE_SPSC_RING_H
