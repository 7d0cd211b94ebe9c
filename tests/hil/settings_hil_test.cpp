// The settings on the real image in simavr (HIL): a setting saved over the wire is in the chip's
// EEPROM and survives an image reset; a corrupt EEPROM gives the defaults and the image says so
// in HELLO and STATUS. Raw frames in and out of AvrMachine, in simulated time.
#include <gtest/gtest.h>

#include <deque>
#include <vector>

#include "autoseal/core/controller.h"
#include "autoseal/crc16.h"
#include "autoseal/frame.h"
#include "autoseal/messages.h"
#include "autoseal/sim/avr_machine.h"

#ifndef SEALFW_ELF
#error "SEALFW_ELF must name the firmware image"
#endif

namespace autoseal::sim {
namespace {

using core::Controller;
using core::SettingId;

constexpr uint8_t id_of(SettingId id) { return static_cast<uint8_t>(id); }

// The image behind a raw-frame host end: frames out, replies decoded as they arrive.
class ImageHost {
 public:
  // `eeprom`: the chip's EEPROM at power-up (empty: blank).
  explicit ImageHost(const std::vector<uint8_t>& eeprom = {})
      : machine(SEALFW_ELF, PlantParams{}, 115200) {
    if (!eeprom.empty()) machine.set_eeprom(eeprom);
  }

  template <typename Message>
  uint8_t send(const Message& message) {
    const uint8_t seq = ++seq_;
    uint8_t wire[1 + kMaxWireFrameSize];
    wire[0] = kFrameDelimiter;
    const size_t n = encode_message(message, seq, wire + 1, sizeof wire - 1);
    EXPECT_GT(n, 0u);
    machine.host_write(wire, n + 1);
    return seq;
  }

  // Runs the image until a reply of type Message that `accept` takes arrives (true), or
  // `max_ms` of simulated time pass (false).
  template <typename Message, typename Accept>
  bool wait_for(Message* out, Accept accept, uint32_t max_ms = 2000) {
    for (uint32_t ms = 0; ms < max_ms; ++ms) {
      machine.step();
      for (uint8_t byte : machine.host_read()) {
        if (decoder_.push(byte) == FrameStatus::kFrame &&
            decoder_.type() == static_cast<uint8_t>(Message::kType) &&
            decode_message(decoder_, out) == DecodeResult::kOk && accept(*out)) {
          return true;
        }
      }
    }
    return false;
  }
  template <typename Message>
  bool wait_for(Message* out, uint32_t max_ms = 2000) {
    return wait_for(out, [](const Message&) { return true; }, max_ms);
  }
  bool acked(uint8_t seq) {
    AckMsg a{};
    return wait_for(&a, [seq](const AckMsg& m) { return m.acked_seq == seq; });
  }
  int32_t get(SettingId id) {
    const uint8_t seq = send(GetSettingMsg{id_of(id)});
    SettingMsg s{};
    EXPECT_TRUE(wait_for(&s, [seq](const SettingMsg& m) { return m.request_seq == seq; }));
    return s.value;
  }
  StatusMsg status() {
    send(GetStatusMsg{});
    StatusMsg s{};
    EXPECT_TRUE(wait_for(&s));
    return s;
  }

  AvrMachine machine;

 private:
  FrameDecoder decoder_;
  uint8_t seq_ = 0;
};

TEST(HilSettings, ASavedSettingSurvivesAnImageReset) {
  ImageHost host;
  HelloMsg h{};
  ASSERT_TRUE(host.wait_for(&h)) << "no HELLO at boot";
  EXPECT_EQ(h.settings_origin, SettingsOrigin::kDefaultsBlank);
  EXPECT_EQ(h.settings_count, core::kSettingsCount);
  EXPECT_EQ(h.travel_x_mm, 500);

  host.status();
  const uint32_t before_settings = host.machine.cost().after_pass_cycles_max;
  ASSERT_TRUE(host.acked(host.send(SetSettingMsg{id_of(SettingId::travel_x_mm), 480})));
  ASSERT_TRUE(host.acked(host.send(SetSettingMsg{id_of(SettingId::homing_feed_mm_s), 3})));
  EXPECT_EQ(host.get(SettingId::travel_x_mm), 480);
  EXPECT_TRUE(host.status().flags & kFlagSettingsUnsaved);
  const uint32_t before_save = host.machine.cost().after_pass_cycles_max;
  ASSERT_TRUE(host.acked(host.send(SaveSettingsMsg{})));
  StatusMsg done{};
  ASSERT_TRUE(host.wait_for(
      &done, [](const StatusMsg& s) { return s.settings_origin == SettingsOrigin::kStored; }))
      << "no STATUS saying the save completed";
  EXPECT_EQ(done.flags & (kFlagSettingsSaving | kFlagSettingsUnsaved), 0);
  // A byte a pass: the control period was never late, and neither GET/SET nor the save made the
  // longest stretch of a pass after its control tick (HELLO's or STATUS's, ~9000 cycles) longer
  // by more than 1000 cycles (62 us).
  const FirmwareCost cost = host.machine.cost();
  EXPECT_EQ(cost.missed_ticks, 0u);
  EXPECT_LE(cost.after_pass_cycles_max, before_settings + 1000)
      << "before the settings: " << before_settings << ", before the save: " << before_save;
  // The image went into the chip's EEPROM, in the documented format.
  const std::vector<uint8_t> eeprom = host.machine.eeprom();
  ASSERT_EQ(eeprom.size(), 4096u);
  const uint8_t* image = eeprom.data() + Controller::kSettingsEepromAddress;
  EXPECT_EQ(image[0], 'A');
  EXPECT_EQ(image[1], 'S');
  EXPECT_EQ(image[2], AUTOSEAL_SETTINGS_LAYOUT_VERSION);
  EXPECT_EQ(image[3], core::kSettingsCount);
  const size_t size = Controller::kSettingsImageSize;
  EXPECT_EQ(crc16(image, size - 2), image[size - 2] | image[size - 1] << 8);

  host.machine.reset(ResetCause::kExternal);
  ASSERT_TRUE(host.wait_for(&h)) << "no HELLO after the reset";
  EXPECT_EQ(h.reset_cause, ResetCause::kExternal);
  EXPECT_EQ(h.settings_origin, SettingsOrigin::kStored);
  EXPECT_EQ(h.travel_x_mm, 480);
  EXPECT_EQ(h.homing_feed_mm_s, 3);
  EXPECT_EQ(host.get(SettingId::travel_x_mm), 480);
  EXPECT_EQ(host.status().settings_origin, SettingsOrigin::kStored);
}

TEST(HilSettings, ACorruptEepromGivesTheDefaultsAndSaysSoInHelloAndStatus) {
  // A saved image first, from the image itself, with one byte of it then flipped.
  std::vector<uint8_t> eeprom;
  {
    ImageHost host;
    HelloMsg h{};
    ASSERT_TRUE(host.wait_for(&h));
    ASSERT_TRUE(host.acked(host.send(SetSettingMsg{id_of(SettingId::travel_y_mm), 300})));
    ASSERT_TRUE(host.acked(host.send(SaveSettingsMsg{})));
    StatusMsg done{};
    ASSERT_TRUE(host.wait_for(
        &done, [](const StatusMsg& s) { return s.settings_origin == SettingsOrigin::kStored; }));
    eeprom = host.machine.eeprom();
  }
  eeprom[Controller::kSettingsEepromAddress + 4 + 4 * id_of(SettingId::travel_y_mm)] ^= 0x01;
  ImageHost host(eeprom);
  HelloMsg h{};
  ASSERT_TRUE(host.wait_for(&h));
  EXPECT_EQ(h.settings_origin, SettingsOrigin::kDefaultsCorrupt);
  EXPECT_EQ(h.travel_y_mm, 400) << "the default, not the stored 300 nor the flipped 301";
  const StatusMsg s = host.status();
  EXPECT_EQ(s.settings_origin, SettingsOrigin::kDefaultsCorrupt);
  EXPECT_EQ(s.flags & (kFlagSettingsSaving | kFlagSettingsUnsaved), 0);
  EXPECT_EQ(host.get(SettingId::travel_y_mm), 400);
}

}  // namespace
}  // namespace autoseal::sim
