// sealsim keeps the controller's EEPROM in a file (--eeprom): a setting changed and saved over the
// pty in one sealsim process is there after a restart with the same file; a corrupt file gives
// the defaults and says so; a file of the wrong size is refused before anything runs. The real
// sealsim binary, a raw-frame client on its pty (tests/support's raw_frame_pty.h), wall time.
#include <stdlib.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <csignal>
#include <filesystem>
#include <fstream>
#include <string>
#include <thread>
#include <vector>

#include <gtest/gtest.h>

#include "autoseal/core/controller.h"
#include "autoseal/testing/raw_frame_pty.h"
#include "process.h"

#ifndef SEALSIM_PATH
#error "SEALSIM_PATH must name the sealsim binary"
#endif

namespace autoseal {
namespace {

using namespace std::chrono_literals;
using sender::testing::Child;
using testing::RawFramePty;

std::string temp_path(const std::string& name) {
  return std::string(::testing::TempDir()) + "/autoseal_settings_" + std::to_string(getpid()) + "_" +
         name;
}

constexpr uint8_t id_of(core::SettingId id) { return static_cast<uint8_t>(id); }

// Built twice: for the host core (tests/integration) and, with SEALFW_ELF defined, for the
// real image in simavr (tests/hil), whose --eeprom is the simulated chip's own EEPROM.
std::vector<std::string> sealsim_argv(const std::string& link, const std::string& eeprom) {
#ifdef SEALFW_ELF
  return {SEALSIM_PATH, "--firmware", SEALFW_ELF, "--speed", "2", "--seed", "11", "--link", link,
          "--eeprom", eeprom};
#else
  return {SEALSIM_PATH, "--speed", "5", "--seed", "11", "--link", link, "--eeprom", eeprom};
#endif
}

// One sealsim run with `eeprom` as its --eeprom, served at `link`.
class Sealsim {
 public:
  Sealsim(const std::string& eeprom, const std::string& name)
      : link_(temp_path(name + ".pty")),
        child_(sealsim_argv(link_, eeprom), temp_path(name + ".out"), temp_path(name + ".err")) {}

  // The pty, once sealsim has made its link (at most 10 s).
  bool wait_for_link() {
    const auto deadline = std::chrono::steady_clock::now() + 10s;
    while (std::chrono::steady_clock::now() < deadline) {
      if (std::filesystem::is_symlink(link_)) return true;
      if (!child_.running()) return false;
      std::this_thread::sleep_for(10ms);
    }
    return false;
  }
  // SIGTERM, as a user's Ctrl-C: sealsim writes the EEPROM file on its way out.
  std::optional<int> stop() {
    child_.signal(SIGTERM);
    return child_.wait(20s);
  }
  const std::string& link() const { return link_; }
  Child& child() { return child_; }

 private:
  std::string link_;
  Child child_;
};

HelloMsg connect(RawFramePty& pty) {
  HelloMsg h{};
  pty.send(ConnectMsg{});
  EXPECT_TRUE(pty.wait_for(&h, [](const HelloMsg&) { return true; }, 5s)) << "no HELLO";
  return h;
}

bool acked(RawFramePty& pty, uint8_t seq) {
  AckMsg a{};
  return pty.wait_for(&a, [seq](const AckMsg& m) { return m.acked_seq == seq; }, 5s);
}

std::vector<uint8_t> read_file(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  return std::vector<uint8_t>((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
}

TEST(SealsimSettings, ASavedSettingIsThereAfterARestartWithTheSameFile) {
  const std::string eeprom = temp_path("restart.eeprom");
  std::filesystem::remove(eeprom);
  {
    Sealsim sim(eeprom, "first");
    ASSERT_TRUE(sim.wait_for_link()) << sim.child().errors();
    RawFramePty pty(sim.link());
    ASSERT_TRUE(pty.is_open()) << pty.error();
    const HelloMsg h = connect(pty);
    EXPECT_EQ(h.settings_origin, SettingsOrigin::kDefaultsBlank) << "a new file: a blank EEPROM";
    EXPECT_EQ(h.travel_x_mm, 500);
    ASSERT_TRUE(acked(pty, pty.send(SetSettingMsg{id_of(core::SettingId::travel_x_mm), 480})));
    ASSERT_TRUE(acked(pty, pty.send(SaveSettingsMsg{})));
    StatusMsg s{};
    ASSERT_TRUE(pty.wait_for(
        &s, [](const StatusMsg& m) { return m.settings_origin == SettingsOrigin::kStored; }, 5s))
        << "no STATUS saying the save completed";
    EXPECT_EQ(s.flags & (kFlagSettingsSaving | kFlagSettingsUnsaved), 0);
    // Written when the save completes, not only at exit.
    const auto deadline = std::chrono::steady_clock::now() + 5s;
    while (!std::filesystem::exists(eeprom) && std::chrono::steady_clock::now() < deadline) {
      std::this_thread::sleep_for(10ms);
    }
    EXPECT_TRUE(std::filesystem::exists(eeprom)) << "the file after the save, before the exit";
    ASSERT_TRUE(acked(pty, pty.send(SetSettingMsg{id_of(core::SettingId::travel_y_mm), 350})));
    EXPECT_EQ(sim.stop(), 0) << sim.child().errors();  // travel_y_mm is not saved
  }
  ASSERT_EQ(read_file(eeprom).size(), 4096u);
  {
    Sealsim sim(eeprom, "second");
    ASSERT_TRUE(sim.wait_for_link()) << sim.child().errors();
    RawFramePty pty(sim.link());
    ASSERT_TRUE(pty.is_open()) << pty.error();
    const HelloMsg h = connect(pty);
    EXPECT_EQ(h.settings_origin, SettingsOrigin::kStored);
    EXPECT_EQ(h.travel_x_mm, 480);
    EXPECT_EQ(h.travel_y_mm, 400) << "a change that was never saved is not kept";
    SettingMsg setting{};
    const uint8_t seq = pty.send(GetSettingMsg{id_of(core::SettingId::travel_x_mm)});
    ASSERT_TRUE(pty.wait_for(&setting, [seq](const SettingMsg& m) { return m.request_seq == seq; }, 5s));
    EXPECT_EQ(setting.value, 480);
    EXPECT_EQ(sim.stop(), 0) << sim.child().errors();
  }
}

TEST(SealsimSettings, ACorruptFileGivesTheDefaultsAndSaysSo) {
  const std::string eeprom = temp_path("corrupt.eeprom");
  std::vector<uint8_t> bytes(4096, 0xFF);
  const char magic[] = {'A', 'S', 1, 2, 3, 4};  // a header, then no valid CRC
  std::copy(std::begin(magic), std::end(magic), bytes.begin() + core::Controller::kSettingsEepromAddress);
  std::ofstream(eeprom, std::ios::binary).write(reinterpret_cast<const char*>(bytes.data()), 4096);
  Sealsim sim(eeprom, "corrupt");
  ASSERT_TRUE(sim.wait_for_link()) << sim.child().errors();
  RawFramePty pty(sim.link());
  ASSERT_TRUE(pty.is_open()) << pty.error();
  const HelloMsg h = connect(pty);
  EXPECT_EQ(h.settings_origin, SettingsOrigin::kDefaultsCorrupt);
  EXPECT_EQ(h.travel_x_mm, 500);
  StatusMsg s{};
  pty.send(GetStatusMsg{});
  ASSERT_TRUE(pty.wait_for(&s, [](const StatusMsg&) { return true; }, 5s));
  EXPECT_EQ(s.settings_origin, SettingsOrigin::kDefaultsCorrupt);
  EXPECT_EQ(sim.stop(), 0);
  // (The image's boot counter, below the settings, may have changed: the chip's EEPROM as it is.)
  const std::vector<uint8_t> after = read_file(eeprom);
  ASSERT_EQ(after.size(), bytes.size());
  const size_t at = core::Controller::kSettingsEepromAddress;
  EXPECT_TRUE(std::equal(after.begin() + at, after.end(), bytes.begin() + at))
      << "no save: the settings' bytes as they were";
}

#ifndef SEALFW_ELF  // the file's place is sealsim's business, the same for both controllers
// Saves one setting in a sealsim started with `eeprom_args` and the environment it inherits.
void save_one_setting(const std::vector<std::string>& eeprom_args, const std::string& name) {
  const std::string link = temp_path(name + ".pty");
  std::vector<std::string> argv = {SEALSIM_PATH, "--speed", "5", "--link", link};
  argv.insert(argv.end(), eeprom_args.begin(), eeprom_args.end());
  Child child(argv, temp_path(name + ".out"), temp_path(name + ".err"));
  const auto deadline = std::chrono::steady_clock::now() + 10s;
  while (!std::filesystem::is_symlink(link) && std::chrono::steady_clock::now() < deadline) {
    std::this_thread::sleep_for(10ms);
  }
  RawFramePty pty(link);
  ASSERT_TRUE(pty.is_open()) << pty.error() << child.errors();
  ASSERT_TRUE(acked(pty, pty.send(SetSettingMsg{id_of(core::SettingId::travel_x_mm), 470})));
  ASSERT_TRUE(acked(pty, pty.send(SaveSettingsMsg{})));
  StatusMsg s{};
  ASSERT_TRUE(pty.wait_for(
      &s, [](const StatusMsg& m) { return m.settings_origin == SettingsOrigin::kStored; }, 5s));
  child.signal(SIGTERM);
  EXPECT_EQ(child.wait(20s), 0) << child.errors();
}

TEST(SealsimSettings, TheDefaultFileIsUnderXdgStateHomeAndNoneKeepsNone) {
  const std::string state = temp_path("state");
  std::filesystem::remove_all(state);
  ASSERT_EQ(setenv("XDG_STATE_HOME", state.c_str(), 1), 0);  // the children inherit it
  save_one_setting({"--eeprom", "none"}, "none");
  EXPECT_FALSE(std::filesystem::exists(state)) << "--eeprom none writes nothing";
  save_one_setting({}, "default");
  const std::string file = state + "/autoseal/sealsim.eeprom";
  EXPECT_EQ(read_file(file).size(), 4096u) << file;
}
#endif

TEST(SealsimSettings, AFileOfTheWrongSizeIsRefusedNamingIt) {
  const std::string eeprom = temp_path("short.eeprom");
  std::ofstream(eeprom, std::ios::binary) << "not an eeprom";
  Sealsim sim(eeprom, "short");
  EXPECT_EQ(sim.child().wait(10s), 2);
  const std::string errors = sim.child().errors();
  EXPECT_NE(errors.find(eeprom + " has 13 bytes, expected 4096"), std::string::npos) << errors;
}

}  // namespace
}  // namespace autoseal
