// The jog's keys (sealsend_machine's jog_terminal): what each typed sequence means, and that a
// byte the jog does not use reaches a program's extension (sealcal teach's Enter, u, f).
#include <gtest/gtest.h>

#include <string>
#include <vector>

#include "jog_terminal.h"

namespace autoseal::sealsend {
namespace {

std::vector<JogKey> keys_of(std::string_view typed) {
  std::vector<JogKey> keys;
  for_each_jog_key(typed, [](const JogKey& key, void* out) { static_cast<std::vector<JogKey>*>(out)->push_back(key); },
                   &keys);
  return keys;
}

TEST(JogKeys, ArrowsAndLettersMoveStepsSwitchAndQLeaves) {
  const auto keys = keys_of("\x1b[A\x1b[Bhl3c q");
  ASSERT_EQ(keys.size(), 8u);
  EXPECT_EQ(keys[0].kind, JogKey::Kind::kMove);
  EXPECT_EQ(keys[0].sy, 1);
  EXPECT_EQ(keys[1].sy, -1);
  EXPECT_EQ(keys[2].sx, -1);
  EXPECT_EQ(keys[3].sx, 1);
  EXPECT_EQ(keys[4].kind, JogKey::Kind::kStep);
  EXPECT_DOUBLE_EQ(keys[4].step_mm, 10.0);
  EXPECT_EQ(keys[5].kind, JogKey::Kind::kContinuous);
  EXPECT_EQ(keys[6].kind, JogKey::Kind::kStop);
  EXPECT_EQ(keys[7].kind, JogKey::Kind::kQuit);
  for (const JogKey& k : keys) EXPECT_EQ(k.typed, 0) << "the jog's own keys are not passed on";
}

TEST(JogKeys, UnusedBytesArePassedOnAsTyped) {
  const auto keys = keys_of("\nuf\r");
  ASSERT_EQ(keys.size(), 4u);
  const char expected[] = {'\n', 'u', 'f', '\r'};
  for (size_t i = 0; i < keys.size(); ++i) {
    EXPECT_EQ(keys[i].kind, JogKey::Kind::kNone);
    EXPECT_EQ(keys[i].typed, expected[i]);
  }
}

TEST(JogKeys, AnUnknownEscapeSequenceIsNoKeyAndNothingPassedOn) {
  const auto keys = keys_of("\x1b[Z");
  ASSERT_EQ(keys.size(), 1u);
  EXPECT_EQ(keys[0].kind, JogKey::Kind::kNone);
  EXPECT_EQ(keys[0].typed, 0);
}

}  // namespace
}  // namespace autoseal::sealsend
