// What answered on a port where the controller did not (foreign_firmware.h, connect_wait.h):
// GRBL's banner, Marlin's start, an STK500v2 reply (with its checksum), STK500v1's INSYNC OK; our
// own frames and line noise are nothing; the connect wait asks a bootloader once, then gives up
// with what answered.
#include "autoseal/sender/foreign_firmware.h"

#include <gtest/gtest.h>

#include <string>
#include <vector>

#include "autoseal/sender/connect_wait.h"

namespace autoseal::sender {
namespace {

using std::chrono::milliseconds;

std::string found_in(const std::string& bytes) {
  ForeignFirmware f;
  f.feed({reinterpret_cast<const uint8_t*>(bytes.data()), bytes.size()});
  return f.found();
}

// The Mega bootloader's answer to a sign-on: STATUS_CMD_OK and "AVRISP_2".
std::string stk500v2_sign_on_answer() {
  std::string m = {'\x1B', '\x01', '\x00', '\x0B', '\x0E', '\x01', '\x00', '\x08'};
  m += "AVRISP_2";
  char x = 0;
  for (char c : m) x = static_cast<char>(x ^ c);
  return m + x;
}

TEST(ForeignFirmware, GrblsBannerIsNamedWithItsLine) {
  const std::string f = found_in("\r\nGrbl 1.1h ['$' for help]\r\n");
  EXPECT_EQ(f, "GRBL (\"Grbl 1.1h ['$' for help]\")");
}

TEST(ForeignFirmware, MarlinIsKnownByItsStartLineOrName) {
  EXPECT_EQ(found_in("start\necho:Marlin bugfix-2.1.x\n"), "Marlin (\"echo:Marlin bugfix-2.1.x\")");
  EXPECT_EQ(found_in("start\n"), "Marlin (its \"start\" line)");
  EXPECT_EQ(found_in("restarted\n"), "") << "only a line that is 'start'";
}

TEST(ForeignFirmware, AnStk500v2ReplyCountsOnlyWithAGoodChecksum) {
  const std::string reply = stk500v2_sign_on_answer();
  EXPECT_NE(found_in(reply).find("STK500v2 bootloader"), std::string::npos) << found_in(reply);
  EXPECT_NE(found_in("\x05noise" + reply.substr(0, 7) + reply).find("STK500v2"), std::string::npos)
      << "found after noise and a cut-off copy";
  std::string bad = reply;
  bad.back() = static_cast<char>(bad.back() ^ 1);
  EXPECT_EQ(found_in(bad), "");
}

TEST(ForeignFirmware, Stk500v1InsyncOkIsOptiboot) {
  EXPECT_NE(found_in(std::string("\x14\x10", 2)).find("STK500v1"), std::string::npos);
}

TEST(ForeignFirmware, OurOwnFramesAndLineNoiseAreNothing) {
  EXPECT_EQ(found_in(std::string("\x00\x03\x07\x05\x03\xF9\xB6\x00", 8)), "");
  EXPECT_EQ(found_in(std::string(200, '\xFF')), "");
  EXPECT_EQ(found_in(""), "");
}

TEST(ForeignFirmware, TheBootloaderQuestionIsASignOnThenGetSync) {
  const auto q = bootloader_question();
  ASSERT_EQ(q.size(), 11u);
  uint8_t x = 0;
  for (size_t i = 0; i < 6; ++i) x = static_cast<uint8_t>(x ^ q[i]);
  EXPECT_EQ(q[6], x) << "the sign-on's checksum";
  EXPECT_EQ(q[5], 0x01) << "CMD_SIGN_ON";
  EXPECT_EQ(q[7], 0x30);
  EXPECT_EQ(q[8], 0x20);
}

TEST(ConnectWait, ProbesThenAsksABootloaderOnceThenGivesUpWithWhatAnswered) {
  ConnectWait w;
  const TimePoint t0{};
  w.begin(t0, milliseconds(1000), milliseconds(250), milliseconds(3000));
  EXPECT_EQ(w.service(t0), ConnectWait::Due::kNothing) << "silence first";
  EXPECT_EQ(w.next_deadline(), t0 + milliseconds(1000));
  EXPECT_EQ(w.service(t0 + milliseconds(1000)), ConnectWait::Due::kConnect);
  EXPECT_EQ(w.service(t0 + milliseconds(2750)), ConnectWait::Due::kConnect) << "the last probe";
  // The line goes quiet for 500 ms before the question, as avrdude's sign-on follows its reset
  // pulse (sealsim --bootloader takes only a sign-on after 250 ms of quiet as that pulse).
  EXPECT_EQ(w.service(t0 + milliseconds(3000)), ConnectWait::Due::kNothing);
  EXPECT_EQ(w.next_deadline(), t0 + milliseconds(3250));
  EXPECT_EQ(w.service(t0 + milliseconds(3100)), ConnectWait::Due::kNothing) << "no probe meanwhile";
  EXPECT_EQ(w.service(t0 + milliseconds(3250)), ConnectWait::Due::kBootloaderQuestion);
  EXPECT_EQ(w.next_deadline(), t0 + milliseconds(3550));
  EXPECT_EQ(w.service(t0 + milliseconds(3400)), ConnectWait::Due::kNothing) << "no probe meanwhile";
  const std::string reply = stk500v2_sign_on_answer();
  w.feed({reinterpret_cast<const uint8_t*>(reply.data()), reply.size()});
  EXPECT_EQ(w.service(t0 + milliseconds(3550)), ConnectWait::Due::kGiveUp);
  EXPECT_NE(w.give_up_message().find("not the autoseal controller: an STK500v2 bootloader"),
            std::string::npos) << w.give_up_message();
  EXPECT_NE(w.give_up_message().find("--target flash"), std::string::npos);
}

TEST(ConnectWait, ABannerSeenAlreadyNeedsNoQuestion) {
  ConnectWait w;
  const TimePoint t0{};
  w.begin(t0, milliseconds(1000), milliseconds(250), milliseconds(3000));
  const std::string banner = "Grbl 1.1f ['$' for help]\r\n";
  w.feed({reinterpret_cast<const uint8_t*>(banner.data()), banner.size()});
  EXPECT_EQ(w.service(t0 + milliseconds(3000)), ConnectWait::Due::kGiveUp);
  EXPECT_NE(w.give_up_message().find("GRBL"), std::string::npos);
  ConnectWait silent;
  silent.begin(t0, milliseconds(1000), milliseconds(250), milliseconds(3000));
  EXPECT_EQ(silent.service(t0 + milliseconds(3000)), ConnectWait::Due::kBootloaderQuestion);
  EXPECT_EQ(silent.service(t0 + milliseconds(3300)), ConnectWait::Due::kGiveUp);
  EXPECT_NE(silent.give_up_message().find("no controller answered: no HELLO within 3.0 s"),
            std::string::npos) << silent.give_up_message();
}

}  // namespace
}  // namespace autoseal::sender
