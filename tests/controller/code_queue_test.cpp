// CodeQueue::push_packed against code-by-code pushes: every alignment of source and queue
// nibbles, partial fits, and wrap-around of the ring.
#include "autoseal/core/code_queue.h"

#include <gtest/gtest.h>

#include <random>
#include <vector>

namespace autoseal::core {
namespace {

std::vector<uint8_t> pack(const std::vector<uint8_t>& values) {
  std::vector<uint8_t> packed((values.size() + 1) / 2, 0);
  for (size_t i = 0; i < values.size(); ++i) {
    packed[i / 2] = static_cast<uint8_t>(packed[i / 2] | (i % 2 == 0 ? values[i] << 4 : values[i]));
  }
  return packed;
}

TEST(CodeQueue, PushPackedEqualsPushingEachCode) {
  std::mt19937 rng(4);
  for (int trial = 0; trial < 400; ++trial) {
    // Start the queue anywhere in the ring (odd and even), partly filled.
    const uint32_t start = static_cast<uint32_t>(rng() % 3000);
    const uint16_t filled = static_cast<uint16_t>(rng() % CodeQueue::kCapacity);
    CodeQueueStorage packed_storage{};
    CodeQueueStorage reference_storage{};
    CodeQueue packed_queue(packed_storage);
    CodeQueue reference(reference_storage);
    packed_queue.reset(start);
    reference.reset(start);
    for (uint16_t i = 0; i < filled; ++i) {
      const auto code = direction_code_from_value(static_cast<uint8_t>(rng() % 9));
      packed_queue.push(code);
      reference.push(code);
    }
    std::vector<uint8_t> values(1 + rng() % 240);
    for (auto& v : values) v = static_cast<uint8_t>(rng() % 9);
    const std::vector<uint8_t> packed = pack(values);
    const uint16_t first = static_cast<uint16_t>(rng() % values.size());
    const uint16_t count = static_cast<uint16_t>(values.size() - first);

    const uint16_t queued = packed_queue.push_packed(packed.data(), first, count);
    uint16_t expected = 0;
    for (uint16_t i = first; i < values.size() && reference.free_space() != 0; ++i, ++expected) {
      reference.push(direction_code_from_value(values[i]));
    }
    ASSERT_EQ(queued, expected) << "trial " << trial;
    ASSERT_EQ(packed_queue.next_index(), reference.next_index());
    for (uint32_t index = packed_queue.done_index(); index < packed_queue.next_index(); ++index) {
      ASSERT_EQ(packed_queue.at(index), reference.at(index)) << "trial " << trial << " index " << index;
    }
  }
}

TEST(CodeQueue, PushPackedStopsWhenFull) {
  CodeQueueStorage storage{};
  CodeQueue q(storage);
  q.reset(7);
  const std::vector<uint8_t> packed(CodeQueue::kCapacity, 0x22);
  EXPECT_EQ(q.push_packed(packed.data(), 0, 2 * CodeQueue::kCapacity), CodeQueue::kCapacity);
  EXPECT_EQ(q.free_space(), 0);
  EXPECT_EQ(q.push_packed(packed.data(), 0, 10), 0);
  EXPECT_EQ(q.next_index(), 7u + CodeQueue::kCapacity);
}

}  // namespace
}  // namespace autoseal::core
