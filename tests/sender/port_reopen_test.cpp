// The board's reset when its port is opened (the Mega's DTR auto-reset, as sealsim models it):
// sealsend leaves HUPCL cleared, so the next sealsend finds the same controller session, while a
// program that closes the port with HUPCL set makes the next open reset the board. Each run is
// `sealsend where` (a job's runs are tested in sealsend_cli_test and machine_cli_test).
#include <gtest/gtest.h>

#include <optional>
#include <string>
#include <vector>

#include "sealsend_harness.h"

namespace autoseal::sender::testing {
namespace {

// `sealsend where` on `port`: exit 0, and the controller's HELLO.
Hello run_job(const TempDir& dir, const std::string& port) {
  const SendResult r = run_sealsend(dir, {"--port", port, "--json", "where"}, seconds(30));
  EXPECT_EQ(r.code, 0) << r.err;
  const auto hello = hello_of(r.out);
  EXPECT_TRUE(hello.has_value()) << r.out;
  return hello.value_or(Hello{});
}

TEST(PortReopen, TwoSealsendRunsInARowFindTheSameSession) {
  TempDir dir;
  write_codes(dir.file("job.txt"), 40, 31);
  Sealsim sim(dir, {"--speed", "20", "--seed", "31"});
  const Hello first = run_job(dir, sim.pty());
  const Hello second = run_job(dir, sim.pty());
  const std::string stats = sim.stop();
  EXPECT_NE(first.session_id, 0u);
  EXPECT_EQ(second.session_id, first.session_id) << "the second open reset the board";
  EXPECT_TRUE(contains(stats, "resets on open:      0 of 2 opens")) << stats;
}

TEST(PortReopen, AnOpenAfterACloseWithHupclSetResetsTheBoard) {
  TempDir dir;
  write_codes(dir.file("job.txt"), 40, 32);
  Sealsim sim(dir, {"--speed", "20", "--seed", "32"});
  const Hello first = run_job(dir, sim.pty());
  ASSERT_TRUE(open_and_close_with_hupcl(sim.pty()));
  const Hello second = run_job(dir, sim.pty());
  const std::string stats = sim.stop();
  EXPECT_NE(second.session_id, first.session_id) << "the open after the hang-up did not reset";
  EXPECT_EQ(second.reset_cause, "external reset");
  // The fixture's own open found DTR held (sealsend had cleared HUPCL): only sealsend's reset.
  EXPECT_TRUE(contains(stats, "resets on open:      1 of 3 opens")) << stats;
}

TEST(PortReopen, WithoutTheModelAnOpenAfterAHangUpResetsNothing) {
  TempDir dir;
  write_codes(dir.file("job.txt"), 40, 33);
  Sealsim sim(dir, {"--speed", "20", "--seed", "33", "--no-reset-on-open"});
  const Hello first = run_job(dir, sim.pty());
  ASSERT_TRUE(open_and_close_with_hupcl(sim.pty()));
  const Hello second = run_job(dir, sim.pty());
  const std::string stats = sim.stop();
  EXPECT_EQ(second.session_id, first.session_id);
  EXPECT_TRUE(contains(stats, "resets on open:      0 of 3 opens (--no-reset-on-open)")) << stats;
}

TEST(PortReopen, SealsendLeavesHupclClearedOnThePort) {
  TempDir dir;
  write_codes(dir.file("job.txt"), 40, 34);
  Sealsim sim(dir, {"--speed", "20", "--seed", "34"});
  // sealsim's port starts as a USB serial port does: HUPCL set.
  EXPECT_EQ(hupcl_on(sim.pty()), std::optional<bool>(true));
  run_job(dir, sim.pty());
  EXPECT_EQ(hupcl_on(sim.pty()), std::optional<bool>(false)) << "sealsend left HUPCL set";
  const std::string stats = sim.stop();
  // The first look (the power-up's open, no reset) closed with HUPCL set: sealsend's open reset
  // the board. (The second look may come too late for the stats' count of opens.)
  EXPECT_TRUE(contains(stats, "resets on open:      1 of ")) << stats;
}

}  // namespace
}  // namespace autoseal::sender::testing
