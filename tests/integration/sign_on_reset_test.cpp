// sealsim --bootloader's reset by avrdude's sign-on (sim/src/sealsim/sign_on_reset.h), alone with
// made-up wall time: a sign-on after a quiet line resets the board and reaches it a call later;
// the same bytes inside a busy stream, or any other first bytes, pass through unchanged and in
// order; a short first burst is released when the host pauses.
#include "sign_on_reset.h"

#include <gtest/gtest.h>

#include <vector>

namespace autoseal::sim {
namespace {

using Bytes = std::vector<uint8_t>;

Bytes sign_on(uint8_t seq) {
  Bytes b = {0x1B, seq, 0x00, 0x01, 0x0E, 0x01};
  uint8_t x = 0;
  for (uint8_t v : b) x = static_cast<uint8_t>(x ^ v);
  b.push_back(x);
  return b;
}

TEST(SignOnReset, KnowsAnStk500v2SignOnByItsChecksum) {
  EXPECT_TRUE(SignOnReset::is_sign_on(sign_on(1)));
  EXPECT_EQ(sign_on(1).back(), 0x14) << "avrdude's first sign-on, as it sends it";
  Bytes bad = sign_on(1);
  bad.back() ^= 1;
  EXPECT_FALSE(SignOnReset::is_sign_on(bad));
  Bytes other = sign_on(1);
  other[5] = 0x03;  // CMD_GET_PARAMETER's id in the command byte
  EXPECT_FALSE(SignOnReset::is_sign_on(other));
  EXPECT_FALSE(SignOnReset::is_sign_on({0x1B, 0x01}));
}

TEST(SignOnReset, ASignOnAfterAQuietLineResetsAndReachesTheBoardNextCall) {
  SignOnReset watch(true);
  bool reset = false;
  EXPECT_TRUE(watch.filter({}, 0.3, &reset).empty());
  EXPECT_FALSE(reset);
  const Bytes frame = sign_on(1);
  EXPECT_TRUE(watch.filter(Bytes(frame.begin(), frame.begin() + 3), 0.001, &reset).empty());
  EXPECT_FALSE(reset) << "three bytes are not a frame yet";
  EXPECT_TRUE(watch.filter(Bytes(frame.begin() + 3, frame.end()), 0.001, &reset).empty());
  EXPECT_TRUE(reset);
  EXPECT_EQ(watch.resets(), 1u);
  const Bytes next = {0x1B, 0x02};
  Bytes expected = frame;
  expected.insert(expected.end(), next.begin(), next.end());
  EXPECT_EQ(watch.filter(next, 0.001, &reset), expected) << "the sign-on first, then what came after";
  EXPECT_FALSE(reset);
}

TEST(SignOnReset, TheSameBytesInABusyStreamOrOtherFirstBytesPassUnchanged) {
  SignOnReset watch(true);
  bool reset = false;
  const Bytes ours = {0x00, 0x07, 0x05, 0x03, 0xF9, 0xB6, 0x00, 0x11};
  EXPECT_EQ(watch.filter(ours, 0.3, &reset), ours) << "8 first bytes, not a sign-on: passed on";
  EXPECT_FALSE(reset);
  EXPECT_EQ(watch.filter(sign_on(9), 0.01, &reset), sign_on(9)) << "no quiet line before it";
  EXPECT_FALSE(reset);
  // A lone byte after a quiet line is held, then released once the host pauses.
  EXPECT_TRUE(watch.filter({0x00}, 0.5, &reset).empty());
  EXPECT_TRUE(watch.filter({}, 0.01, &reset).empty());
  EXPECT_EQ(watch.filter({}, 0.015, &reset), Bytes{0x00});
  EXPECT_FALSE(reset);
  EXPECT_EQ(watch.resets(), 0u);
}

TEST(SignOnReset, OffItChangesNothing) {
  SignOnReset watch(false);
  bool reset = true;
  EXPECT_EQ(watch.filter(sign_on(1), 10.0, &reset), sign_on(1));
  EXPECT_FALSE(reset);
}

}  // namespace
}  // namespace autoseal::sim
