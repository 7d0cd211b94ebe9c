// The job's code queue: direction codes held by absolute index, nibble-packed, fixed capacity.
// It holds the codes [done_index, next_index): queued but not yet executed. Main loop only.
#ifndef AUTOSEAL_CORE_CODE_QUEUE_H
#define AUTOSEAL_CORE_CODE_QUEUE_H

#include <stddef.h>
#include <stdint.h>

#include "autoseal/direction_code.h"

#ifndef AUTOSEAL_QUEUE_CAPACITY
// 512 codes = 256 bytes of RAM; 23 s of motion at full speed, refilled in well under a second at
// 115200 baud.
#define AUTOSEAL_QUEUE_CAPACITY 512
#endif

namespace autoseal {
namespace core {

constexpr uint16_t kCodeQueueCapacity = AUTOSEAL_QUEUE_CAPACITY;
static_assert(kCodeQueueCapacity >= 2 && kCodeQueueCapacity <= 32768 &&
                  (kCodeQueueCapacity & (kCodeQueueCapacity - 1)) == 0,
              "AUTOSEAL_QUEUE_CAPACITY must be a power of two in 2..32768");

// The queue's codes, two a byte. Apart from the queue, so that a controller initialized at
// compile time (the AVR image's, whose initial image is stored in flash as .data) does not carry
// 256 zero bytes in it: the board keeps this zero-initialized (.bss).
struct CodeQueueStorage {
  uint8_t packed[kCodeQueueCapacity / 2];
};

class CodeQueue {
 public:
  static constexpr uint16_t kCapacity = kCodeQueueCapacity;

  // The queue's codes live in `storage`, which must outlive it; one queue a storage.
  explicit constexpr CodeQueue(CodeQueueStorage& storage) : packed_(storage.packed) {}
  CodeQueue(const CodeQueue&) = delete;
  CodeQueue& operator=(const CodeQueue&) = delete;

  // Empties the queue; the next code pushed gets index `first_index`.
  void reset(uint32_t first_index);

  uint32_t done_index() const { return done_; }
  uint32_t next_index() const { return next_; }
  __attribute__((noinline)) uint16_t used() const { return static_cast<uint16_t>(next_ - done_); }
  uint16_t free_space() const { return static_cast<uint16_t>(kCapacity - used()); }
  __attribute__((noinline)) bool empty() const { return next_ == done_; }

  // Appends the code with index next_index(); false when full.
  bool push(DirectionCode code);
  // Appends up to `count` codes from `packed` (two a byte, the earlier in the high nibble, as
  // CODES carries them), starting at its code number `first`, as far as there is room. Returns
  // how many were queued. Whole bytes at a time, copied when the nibbles line up and else each
  // made of two source nibbles: a full CODES frame costs about two thousand AVR cycles either
  // way. The caller has checked the codes.
  uint16_t push_packed(const uint8_t* packed, uint16_t first, uint16_t count);
  // The code with absolute index `index`; the caller keeps done_index() <= index < next_index().
  DirectionCode at(uint32_t index) const;
  // Marks the oldest code executed; false when empty.
  bool pop();

 private:
  uint8_t* packed_;
  uint32_t done_ = 0;
  uint32_t next_ = 0;
};

}  // namespace core
}  // namespace autoseal

#endif  // AUTOSEAL_CORE_CODE_QUEUE_H
