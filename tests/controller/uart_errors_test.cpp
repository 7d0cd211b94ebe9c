// The board's UART errors in STATUS: bytes the simulated board's full RX ring lost are counted
// as overruns, reported from boot on, and start again from zero after a reset.
#include <gtest/gtest.h>

#include "rig.h"

namespace autoseal::test {
namespace {

TEST(UartErrors, RxRingOverflowIsReportedAsOverrunsInStatus) {
  Rig rig;
  // More bytes than the 256-byte RX ring in one go (baud 0: the wire delivers them at once).
  // Delimiters only: nothing to answer, so nothing but the ring limits them.
  rig.send_bytes(std::vector<uint8_t>(600, 0x00));
  const uint32_t lost = rig.machine.rx_overruns();
  ASSERT_GT(lost, 0u);
  rig.replies.clear();
  rig.send(GetStatusMsg{});
  StatusMsg s{};
  ASSERT_TRUE(rig.pop(&s));
  EXPECT_EQ(s.link.uart_overruns, lost);
  EXPECT_EQ(s.link.uart_frame_errors, 0u);
  EXPECT_EQ(rig.controller().link().uart_overruns, lost);

  rig.machine.reset(ResetCause::kSimulated);
  rig.step(2);
  rig.replies.clear();
  rig.send(GetStatusMsg{});
  ASSERT_TRUE(rig.pop(&s));
  EXPECT_EQ(s.link.uart_overruns, 0u) << "counted since boot";
}

}  // namespace
}  // namespace autoseal::test
