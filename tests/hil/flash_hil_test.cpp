// Flashing, end to end with the real programs: sealsim with the Mega 2560's own bootloader on a
// pty, the project's `flash` target (avrdude -c wiring -p m2560, the firmware build's own
// command) writing and verifying sealfw.hex through it, the chip then running that image, and
// sealsend connecting to it, homing and running a job. On an erased board, and on one holding an
// older build whose saved settings must survive the flash. The flash target's port is the --link
// path these tests give sealsim (SEALFW_FLASH_PORT, set when the image's build was configured).
#include <gtest/gtest.h>
#include <signal.h>
#include <unistd.h>

#include <chrono>
#include <filesystem>
#include <string>
#include <thread>
#include <vector>

#include "sealsend_harness.h"

namespace autoseal::hil {
namespace {

using namespace std::chrono_literals;
using namespace autoseal::sender::testing;

const std::string kPort = SEALFW_FLASH_PORT;
const std::string kImage = SEALFW_ELF;
const std::string kOlder = SEALFW_OLDER_ELF;

// `cmake --build IMAGE_DIR --target flash`, as a user runs the firmware preset's.
struct Flashed {
  std::optional<int> code;
  std::string said;
};
Flashed run_flash_target(const TempDir& dir) {
  Child flash({CMAKE_COMMAND_PATH, "--build", SEALFW_IMAGE_DIR, "--target", "flash"},
              dir.file("flash.out"), dir.file("flash.err"));
  Flashed f;
  f.code = flash.wait(240s);
  f.said = flash.output() + flash.errors();
  return f;
}

// The firmware version of the controller's HELLO in sealsend's --json events.
std::string firmware_of(const std::string& out) {
  for (const auto& e : json_lines(out)) {
    if (e.is_object() && e.value("event", "") == "hello") return e.value("firmware", "");
  }
  return "";
}

std::optional<int64_t> setting_of(const std::string& out, const std::string& name, std::string* origin) {
  for (const auto& e : json_lines(out)) {
    if (!e.is_object() || e.value("event", "") != "settings") continue;
    *origin = e.value("origin", "");
    for (const auto& s : e["settings"]) {
      if (s.value("name", "") == name) return s.value("value", int64_t{0});
    }
  }
  return std::nullopt;
}

// sealsim as a Mega with its bootloader, served at the flash target's port.
std::vector<std::string> board_args(const TempDir& dir, std::vector<std::string> more) {
  std::filesystem::remove(kPort);
  std::vector<std::string> args = {"--bootloader", MEGA2560_BOOTLOADER, "--image", kImage,
                                   "--link", kPort, "--trace", dir.file("trace.csv"),
                                   "--power-up", "20,20"};
  args.insert(args.end(), more.begin(), more.end());
  return args;
}

TEST(HilFlash, AnErasedBoardIsToldFromASilentPortByItsBootloadersAnswer) {
  TempDir dir("flash_hil");
  Sealsim sim(dir, board_args(dir, {}));
  const SendResult r = run_sealsend(dir, {"where", "--port", kPort}, 30s);
  const std::string stats = sim.stop();
  EXPECT_EQ(r.code, 3) << r.err;
  EXPECT_TRUE(contains(r.err, "not the autoseal controller: an STK500v2 bootloader (it answered a "
                              "sign-on")) << r.err << "\n" << stats;
  EXPECT_TRUE(contains(r.err, "--target flash")) << r.err;
  EXPECT_TRUE(contains(stats, "image in flash:      none")) << stats;
}

TEST(HilFlash, AnErasedBoardFlashedByTheFlashTargetRunsAJobExactlyOnce) {
  TempDir dir("flash_hil");
  Sealsim sim(dir, board_args(dir, {}));
  const Flashed flashed = run_flash_target(dir);
  ASSERT_EQ(flashed.code, 0) << flashed.said << "\n" << sim.stop();
  EXPECT_TRUE(contains(flashed.said, "bytes of flash written")) << flashed.said;
  EXPECT_TRUE(contains(flashed.said, "bytes of flash verified")) << flashed.said;
  // avrdude closed the port with HUPCL set, so sealsend's open resets the board into its
  // bootloader: sealsend waits it out in silence, and the image it starts says HELLO.
  const auto codes = write_codes(dir.file("job.txt"), 40, 3);
  const SendResult r = run_sealsend(dir, {"--port", kPort, "--json", "--home", dir.file("job.txt")}, 180s);
  const std::string stats = sim.stop();
  ASSERT_EQ(r.code, 0) << r.err << "\n" << stats;
  EXPECT_EQ(firmware_of(r.out), SEALFW_VERSION) << r.out;
  EXPECT_EQ(summary_of(r.out).value("done_index", 0u), codes.size());
  EXPECT_TRUE(contains(stats, "resets by a sign-on: 1 ")) << stats;
  EXPECT_TRUE(contains(stats, "image in flash:      " + kImage)) << stats;
  EXPECT_TRUE(contains(stats, "drive at exit:       x 0, y 0")) << stats;
  expect_each_index_once(read_trace(dir.file("trace.csv")), codes);
}

TEST(HilFlash, FlashingOverAnOlderImageKeepsTheSavedSettingsAndTheNewVersionRunsAJob) {
  TempDir dir("flash_hil");
  Sealsim sim(dir, board_args(dir, {"--firmware", kOlder, "--image", kOlder, "--eeprom",
                                    dir.file("board.eeprom")}));
  const SendResult set = run_sealsend(dir, {"config", "set", "travel_x_mm", "480", "--port", kPort}, 60s);
  ASSERT_EQ(set.code, 0) << set.err;
  const SendResult before = run_sealsend(dir, {"where", "--port", kPort, "--json"}, 60s);
  ASSERT_EQ(before.code, 0) << before.err;
  EXPECT_EQ(firmware_of(before.out), SEALFW_OLDER_VERSION) << before.out;

  const Flashed flashed = run_flash_target(dir);
  ASSERT_EQ(flashed.code, 0) << flashed.said << "\n" << sim.stop();
  EXPECT_TRUE(contains(flashed.said, "bytes of flash verified")) << flashed.said;

  const SendResult after = run_sealsend(dir, {"config", "--port", kPort, "--json"}, 60s);
  ASSERT_EQ(after.code, 0) << after.err;
  EXPECT_EQ(firmware_of(after.out), SEALFW_VERSION) << after.out;
  std::string origin;
  EXPECT_EQ(setting_of(after.out, "travel_x_mm", &origin), 480) << after.out;
  EXPECT_EQ(origin, "stored in EEPROM") << "the EEPROM's settings, as saved before the flash";
  // And the new image runs a job, homed first, each code once.
  const auto codes = write_codes(dir.file("job.txt"), 40, 5);
  const SendResult job = run_sealsend(dir, {"--port", kPort, "--json", "--home", dir.file("job.txt")}, 180s);
  const std::string stats = sim.stop();
  ASSERT_EQ(job.code, 0) << job.err << "\n" << stats;
  EXPECT_EQ(summary_of(job.out).value("done_index", 0u), codes.size());
  expect_each_index_once(read_trace(dir.file("trace.csv")), codes);
  EXPECT_TRUE(contains(stats, "image in flash:      " + kImage)) << stats;
}

}  // namespace
}  // namespace autoseal::hil
