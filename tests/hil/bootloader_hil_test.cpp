// The Mega 2560's own bootloader (Debian's arduino-core-avr stk500v2 build) in simavr's
// ATmega2560, as a board holds it: started at every reset (BOOTRST), it starts the image after its
// wait for a programmer; with an erased application section it keeps the motors off and waits
// again. The bootloader's Intel HEX file is read with file:line errors.
#include <gtest/gtest.h>
#include <unistd.h>

#include <fstream>
#include <stdexcept>
#include <string>

#include "autoseal/sim/avr_machine.h"

namespace autoseal::sim {
namespace {

const std::string kBootloader = MEGA2560_BOOTLOADER;

std::string temp_file(const std::string& name, const std::string& text) {
  const std::string path = std::string(::testing::TempDir()) + "/bootloader_" +
                           std::to_string(getpid()) + "_" + name;
  std::ofstream(path) << text;
  return path;
}

// Simulated ms until the image has started and set its probe (at most `limit_ms`).
std::optional<uint64_t> ms_until_booted(AvrMachine& m, uint64_t limit_ms) {
  for (uint64_t ms = 0; ms < limit_ms; ++ms) {
    m.step();
    if (m.image() != nullptr && m.booted()) return ms;
  }
  return std::nullopt;
}

TEST(HilBootloader, StartsTheImageInFlashAfterItsWait) {
  AvrMachine m(AvrBoard{SEALFW_ELF, kBootloader, {}}, PlantParams{}, 115200);
  ASSERT_TRUE(m.has_bootloader());
  EXPECT_EQ(m.image(), nullptr) << "the bootloader runs first";
  const std::optional<uint64_t> booted = ms_until_booted(m, 5000);
  ASSERT_TRUE(booted.has_value()) << "the image never started";
  ASSERT_NE(m.image(), nullptr);
  EXPECT_EQ(m.image()->elf, SEALFW_ELF);
  EXPECT_EQ(m.drive_x(), 0);
  EXPECT_EQ(m.drive_y(), 0);
  std::printf("the bootloader started the image after %llu ms\n",
              static_cast<unsigned long long>(*booted));
  // A reset goes through the bootloader again, and it starts the same image.
  m.reset(ResetCause::kExternal);
  EXPECT_EQ(m.image(), nullptr);
  EXPECT_TRUE(ms_until_booted(m, 5000).has_value());
  EXPECT_EQ(m.boots(), 2u);
}

TEST(HilBootloader, AnErasedChipKeepsTheMotorsOffAndRunsNoImage) {
  AvrMachine m(AvrBoard{"", kBootloader, {SEALFW_ELF}}, PlantParams{}, 115200);
  for (int ms = 0; ms < 1500; ++ms) {  // past the wait: the jump into erased flash and back
    m.step();
    ASSERT_EQ(m.drive_x(), 0) << "at " << ms << " ms";
    ASSERT_EQ(m.drive_y(), 0) << "at " << ms << " ms";
    ASSERT_FALSE(m.valve_open()) << "at " << ms << " ms";
  }
  EXPECT_EQ(m.image(), nullptr);
  EXPECT_FALSE(m.booted());
  EXPECT_TRUE(m.host_read().empty()) << "nothing but a programmer's questions get an answer";
  const std::vector<uint8_t> flash = m.application_flash();
  ASSERT_EQ(flash.size(), 0x3E000u);
  for (size_t i = 0; i < flash.size(); ++i) ASSERT_EQ(flash[i], 0xFF) << "byte " << i;
}

TEST(HilBootloader, ABadHexFileIsRefusedWithItsLine) {
  const std::string bad = temp_file("bad.hex", ":020000023000CC\n:10E000000D9489F10D94B2F10D94B2F10D94B2F128\n");
  try {
    AvrMachine m(AvrBoard{"", bad, {}}, PlantParams{}, 115200);
    FAIL() << "a bad checksum was accepted";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find(bad + ":2: bad checksum"), std::string::npos) << e.what();
  }
  const std::string low = temp_file("low.hex", ":0400000001020304F2\n:00000001FF\n");
  try {
    AvrMachine m(AvrBoard{"", low, {}}, PlantParams{}, 115200);
    FAIL() << "an image at 0 was taken for a bootloader";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("outside the boot section"), std::string::npos) << e.what();
  }
  const std::string cut = temp_file("cut.hex", ":020000023000CC\n");
  EXPECT_THROW(AvrMachine(AvrBoard{"", cut, {}}, PlantParams{}, 115200), std::runtime_error);
  EXPECT_THROW(AvrMachine(AvrBoard{"", "", {}}, PlantParams{}, 115200), std::invalid_argument);
}

}  // namespace
}  // namespace autoseal::sim
