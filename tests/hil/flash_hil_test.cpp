// Flashing, end to end with the real programs: sealsim with the Mega 2560's own bootloader and an
// erased application section on a pty, the project's `flash` target (avrdude -c wiring -p m2560,
// the firmware build's own command) writing and verifying sealfw.hex through it, and the chip
// then running that image. The flash target's port is the --link path this test gives sealsim
// (SEALFW_FLASH_PORT, set when the image's build was configured).
#include <gtest/gtest.h>
#include <signal.h>
#include <unistd.h>

#include <chrono>
#include <filesystem>
#include <string>
#include <thread>

#include "process.h"

namespace autoseal::hil {
namespace {

using namespace std::chrono_literals;
using sender::testing::Child;

std::string temp_path(const std::string& name) {
  return std::string(::testing::TempDir()) + "/flash_hil_" + std::to_string(getpid()) + "_" + name;
}

bool contains(const std::string& text, const std::string& part) {
  return text.find(part) != std::string::npos;
}

bool wait_for_link(Child& sim, const std::string& link) {
  const auto deadline = std::chrono::steady_clock::now() + 20s;
  while (std::chrono::steady_clock::now() < deadline) {
    if (std::filesystem::is_symlink(link)) return true;
    if (!sim.running()) return false;
    std::this_thread::sleep_for(10ms);
  }
  return false;
}

TEST(HilFlash, TheFlashTargetWritesAndVerifiesTheImageOnAnErasedBoard) {
  const std::string port = SEALFW_FLASH_PORT;
  std::filesystem::remove(port);
  Child sim({SEALSIM_PATH, "--bootloader", MEGA2560_BOOTLOADER, "--image", SEALFW_ELF, "--link",
             port, "--eeprom", "none", "--speed", "2"},
            temp_path("sim.out"), temp_path("sim.err"));
  ASSERT_TRUE(wait_for_link(sim, port)) << sim.errors();
  // The project's command, as a user runs it (cmake --build --preset firmware --target flash).
  Child flash({CMAKE_COMMAND_PATH, "--build", SEALFW_IMAGE_DIR, "--target", "flash"},
              temp_path("flash.out"), temp_path("flash.err"));
  const std::optional<int> flashed = flash.wait(240s);
  const std::string said = flash.output() + flash.errors();
  // The bootloader waits 100 ms after avrdude leaves programming mode, then starts the image;
  // simavr runs slower than real time on a busy machine: give it 3 s of wall time.
  std::this_thread::sleep_for(3s);
  sim.signal(SIGTERM);
  const std::optional<int> sim_code = sim.wait(20s);
  const std::string stats = sim.output();
  ASSERT_EQ(flashed, 0) << said << "\n" << stats;
  EXPECT_TRUE(contains(said, "bytes of flash written")) << said;
  EXPECT_TRUE(contains(said, "bytes of flash verified")) << said;
  EXPECT_EQ(sim_code, 0) << sim.errors();
  EXPECT_TRUE(contains(stats, "resets by a sign-on: 1 ")) << stats;
  // avrdude left the bootloader, which started what it had written: the image sealsim knows.
  EXPECT_TRUE(contains(stats, std::string("image in flash:      ") + SEALFW_ELF)) << stats;
  EXPECT_TRUE(contains(stats, "drive at exit:       x 0, y 0")) << stats;
}

}  // namespace
}  // namespace autoseal::hil
