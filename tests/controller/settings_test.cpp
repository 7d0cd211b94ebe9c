// The machine's settings on the core (tests/controller/rig.h: the real core on the simulated
// board, raw frames in and out): GET_SETTING / SET_SETTING / SAVE_SETTINGS over the wire, the
// ranges and the consistency of the set, the states they are allowed in, the EEPROM image's
// format, a save spread over many main-loop passes, and what a boot makes of a blank, corrupt or
// stored image.
#include <gtest/gtest.h>

#include <string>
#include <vector>

#include "autoseal/core/controller_config.h"
#include "autoseal/crc16.h"
#include "rig.h"

namespace autoseal {
namespace {

using core::Controller;
using core::ControllerConfig;
using core::SettingId;
using test::Rig;

constexpr size_t kImageAt = Controller::kSettingsEepromAddress;
constexpr size_t kImageSize = Controller::kSettingsImageSize;

uint8_t id_of(SettingId id) { return static_cast<uint8_t>(id); }

struct Range {
  const char* name;
  int32_t lo, hi;
};
const std::vector<Range>& ranges() {
  static const std::vector<Range> list = {
#define AUTOSEAL_RANGE(type, name, value, lo, hi, meaning) {#name, lo, hi},
      AUTOSEAL_CONTROLLER_PARAMS(AUTOSEAL_RANGE)
#undef AUTOSEAL_RANGE
  };
  return list;
}

// Each field of the struct by its id, through the list itself (not get_setting's table).
int32_t field(const ControllerConfig& c, uint8_t id) {
  uint8_t n = 0;
#define AUTOSEAL_FIELD(type, name, value, lo, hi, meaning) \
  if (n++ == id) return static_cast<int32_t>(c.name);
  AUTOSEAL_CONTROLLER_PARAMS(AUTOSEAL_FIELD)
#undef AUTOSEAL_FIELD
  ADD_FAILURE() << "no setting " << int(id);
  return 0;
}

SettingMsg get(Rig& rig, uint8_t id) {
  const uint8_t seq = rig.send(GetSettingMsg{id});
  SettingMsg s{};
  uint8_t reply_seq = 0;
  while (rig.pop(&s, &reply_seq)) {
    if (s.request_seq == seq) return s;
  }
  ADD_FAILURE() << "no SETTING for GET_SETTING seq " << int(seq);
  return s;
}

// Sends SET_SETTING; true for an ACK, else the NAK's reason in *reason.
bool set(Rig& rig, uint8_t id, int32_t value, NakReason* reason = nullptr) {
  const uint8_t seq = rig.send(SetSettingMsg{id, value});
  for (const test::Reply& r : rig.replies) {
    if (r.type == static_cast<uint8_t>(MessageType::kAck)) {
      AckMsg a{};
      if (decode_message(r.type, r.body.data(), r.body.size(), &a) == DecodeResult::kOk &&
          a.acked_seq == seq) {
        rig.replies.clear();
        return true;
      }
    }
    if (r.type == static_cast<uint8_t>(MessageType::kNak)) {
      NakMsg n{};
      if (decode_message(r.type, r.body.data(), r.body.size(), &n) == DecodeResult::kOk &&
          n.rejected_seq == seq) {
        if (reason != nullptr) *reason = n.reason;
        rig.replies.clear();
        return false;
      }
    }
  }
  ADD_FAILURE() << "no reply to SET_SETTING seq " << int(seq);
  return false;
}

bool set(Rig& rig, SettingId id, int32_t value, NakReason* reason = nullptr) {
  return set(rig, id_of(id), value, reason);
}

StatusMsg status(Rig& rig) {
  rig.replies.clear();
  rig.send(GetStatusMsg{});
  StatusMsg s{};
  EXPECT_TRUE(rig.pop(&s));
  return s;
}

HelloMsg hello_after_reset(Rig& rig, ResetCause cause = ResetCause::kPowerOn) {
  rig.replies.clear();
  rig.machine.reset(cause);
  rig.step(2);
  HelloMsg h{};
  EXPECT_TRUE(rig.pop(&h));
  return h;
}

// Saves and runs the loop until the save is over; the passes it took (16 a control period).
int save(Rig& rig) {
  rig.replies.clear();
  const uint8_t seq = rig.send(SaveSettingsMsg{});
  EXPECT_EQ(rig.ack(seq).acked_seq, seq);
  int ms = 2;  // send() stepped twice
  while (rig.controller().settings_saving() && ms < 1000) {
    rig.step();
    ++ms;
  }
  EXPECT_FALSE(rig.controller().settings_saving());
  return ms;
}

std::vector<uint8_t> image_of(const Rig& rig) {
  const std::vector<uint8_t>& e = rig.machine.eeprom();
  return std::vector<uint8_t>(e.begin() + kImageAt, e.begin() + kImageAt + kImageSize);
}

// An image of `values` (in list order) with a correct CRC, as a save would write it.
std::vector<uint8_t> image(const std::vector<int32_t>& values) {
  std::vector<uint8_t> b = {'A', 'S', AUTOSEAL_SETTINGS_LAYOUT_VERSION, core::kSettingsCount};
  for (int32_t v : values) {
    const auto u = static_cast<uint32_t>(v);
    for (int i = 0; i < 4; ++i) b.push_back(static_cast<uint8_t>(u >> (8 * i)));
  }
  const uint16_t crc = crc16(b.data(), b.size());
  b.push_back(static_cast<uint8_t>(crc));
  b.push_back(static_cast<uint8_t>(crc >> 8));
  return b;
}

std::vector<int32_t> default_values() {
  std::vector<int32_t> v;
  for (uint8_t id = 0; id < core::kSettingsCount; ++id) v.push_back(field(ControllerConfig{}, id));
  return v;
}

void put_image(Rig& rig, const std::vector<uint8_t>& bytes) {
  std::vector<uint8_t> e = rig.machine.eeprom();
  std::copy(bytes.begin(), bytes.end(), e.begin() + kImageAt);
  rig.machine.set_eeprom(e);
}

TEST(Settings, TheImageSizeAndCountComeFromTheList) {
  EXPECT_EQ(size_t{core::kSettingsCount}, ranges().size());
  EXPECT_EQ(kImageSize, 4 + 4 * ranges().size() + 2);
  EXPECT_LE(kImageAt + kImageSize, sim::SimMachine::kEepromSize);
}

TEST(Settings, GetAnswersEverySettingInUseWithTheGetsSeq) {
  Rig rig;
  for (uint8_t id = 0; id < core::kSettingsCount; ++id) {
    const SettingMsg s = get(rig, id);
    EXPECT_EQ(s.id, id);
    EXPECT_EQ(s.settings_count, core::kSettingsCount);
    EXPECT_EQ(s.value, field(ControllerConfig{}, id)) << ranges()[id].name;
  }
}

TEST(Settings, UnknownIdsAndBadLengthsAreRefused) {
  Rig rig;
  uint8_t seq = rig.send(GetSettingMsg{core::kSettingsCount});
  EXPECT_EQ(rig.nak(seq).reason, NakReason::kBadField);
  NakReason reason{};
  EXPECT_FALSE(set(rig, core::kSettingsCount, 1, &reason));
  EXPECT_EQ(reason, NakReason::kBadField);
  seq = rig.send_raw(static_cast<uint8_t>(MessageType::kGetSetting), {0, 0});
  EXPECT_EQ(rig.nak(seq).reason, NakReason::kBadLength);
  seq = rig.send_raw(static_cast<uint8_t>(MessageType::kSetSetting), {0, 1, 0});
  EXPECT_EQ(rig.nak(seq).reason, NakReason::kBadLength);
  seq = rig.send_raw(static_cast<uint8_t>(MessageType::kSaveSettings), {0});
  EXPECT_EQ(rig.nak(seq).reason, NakReason::kBadLength);
  EXPECT_FALSE(rig.controller().settings_saving());
}

TEST(Settings, EveryValueOutsideItsRangeIsRefusedAndChangesNothing) {
  Rig rig;
  for (uint8_t id = 0; id < core::kSettingsCount; ++id) {
    const Range& r = ranges()[id];
    for (int32_t bad : {r.lo - 1, r.hi + 1}) {
      NakReason reason{};
      EXPECT_FALSE(set(rig, id, bad, &reason)) << r.name << " = " << bad;
      EXPECT_EQ(reason, NakReason::kBadField) << r.name;
      EXPECT_EQ(get(rig, id).value, field(ControllerConfig{}, id)) << r.name;
    }
  }
  EXPECT_FALSE(rig.controller().settings_unsaved());
}

TEST(Settings, EveryValueAtAnEndOfItsRangeIsTakenWhenTheSetStaysConsistent) {
  for (uint8_t id = 0; id < core::kSettingsCount; ++id) {
    const Range& r = ranges()[id];
    for (int32_t ok : {r.lo, r.hi}) {
      ControllerConfig expect{};
      ASSERT_TRUE(core::put_setting(&expect, id, ok)) << r.name;
      Rig rig;
      NakReason reason{};
      const bool taken = set(rig, id, ok, &reason);
      EXPECT_EQ(taken, core::consistent(expect)) << r.name << " = " << ok;
      EXPECT_EQ(get(rig, id).value, taken ? ok : field(ControllerConfig{}, id)) << r.name;
      if (!taken) {
        EXPECT_EQ(reason, NakReason::kBadField) << r.name;
      }
    }
  }
}

TEST(Settings, AGeometryThatPutsASpeedOutsideTheServosClampIsRefused) {
  Rig rig;
  NakReason reason{};
  // 20 mm/s at 65535 counts per 5 mm: 67 108 Q8 counts per tick, above the clamp of 16 384.
  EXPECT_FALSE(set(rig, SettingId::counts_per_rev, 65535, &reason));
  EXPECT_EQ(reason, NakReason::kBadField);
  EXPECT_EQ(rig.controller().config().counts_per_rev, 1920);
  // 2 mm/s (homing feed) at 4 counts per 5 mm rounds to 0 Q8: the axis would never move.
  EXPECT_FALSE(set(rig, SettingId::counts_per_rev, 4, &reason));
  // A slower travel speed first makes room for a finer encoder.
  ASSERT_TRUE(set(rig, SettingId::travel_speed_mm_s, 4));
  ASSERT_TRUE(set(rig, SettingId::homing_seek_mm_s, 4));
  ASSERT_TRUE(set(rig, SettingId::jog_unhomed_mm_s, 4));
  EXPECT_TRUE(set(rig, SettingId::counts_per_rev, 65535));
  EXPECT_TRUE(core::in_range(rig.controller().config()));
}

TEST(Settings, ASetTakesEffectAtOnce) {
  Rig rig;
  ASSERT_TRUE(set(rig, SettingId::step_um, 2500));
  EXPECT_EQ(get(rig, id_of(SettingId::step_um)).value, 2500);
  rig.replies.clear();
  rig.send(ConnectMsg{});
  HelloMsg h{};
  ASSERT_TRUE(rig.pop(&h));
  EXPECT_EQ(h.counts_per_step, 960) << "1920 counts/rev * 2.5 mm / 5 mm";
  EXPECT_EQ(h.step_um, 2500);

  // A derived time: at most one NAK(corrupt) per corrupt_nak_interval_ms.
  ASSERT_TRUE(set(rig, SettingId::corrupt_nak_interval_ms, 1000));
  rig.replies.clear();
  rig.send_bytes({0x05, 0x11, 0x22, 0x33, 0x44, 0x00});
  EXPECT_EQ(rig.count(MessageType::kNak), 1u);
  rig.step(200);  // past the default 50 ms
  rig.send_bytes({0x05, 0x11, 0x22, 0x33, 0x44, 0x00});
  EXPECT_EQ(rig.count(MessageType::kNak), 1u) << "the new interval, not the old one";
  rig.step(1000);
  rig.send_bytes({0x05, 0x11, 0x22, 0x33, 0x44, 0x00});
  EXPECT_EQ(rig.count(MessageType::kNak), 2u);

  const StatusMsg s = status(rig);
  EXPECT_TRUE(s.flags & kFlagSettingsUnsaved);
  EXPECT_FALSE(s.flags & kFlagSettingsSaving);
  EXPECT_EQ(s.settings_origin, SettingsOrigin::kDefaultsBlank);
}

// A SET_SETTING's machine units (divisions: ~14,000 AVR cycles in all) are derived a step per
// service() call, never in one long pass, and before another frame is handled: a MOVE_TO right
// behind the SET sees the new travel.
TEST(Settings, AFrameRightBehindASetSeesItsMachineUnits) {
  Rig rig;
  ASSERT_TRUE(rig.home());
  rig.replies.clear();
  const int32_t x_350_mm = core::um_to_counts(rig.controller().config(), 350000);
  ASSERT_LE(x_350_mm, rig.controller().units().travel_x_counts) << "inside the default travel";
  std::vector<uint8_t> wire(2 * kMaxWireFrameSize);
  size_t n = encode_message(SetSettingMsg{id_of(SettingId::travel_x_mm), 300}, 101, wire.data(),
                            wire.size());
  n += encode_message(MoveToMsg{x_350_mm, 1000, 0}, 102, wire.data() + n, wire.size() - n);
  wire.resize(n);
  rig.send_bytes(wire);  // both frames in one go: the MOVE_TO waits while the units are derived
  EXPECT_EQ(rig.ack(101).acked_seq, 101);
  EXPECT_EQ(rig.nak(102).reason, NakReason::kOutsideTravel) << "the new travel, not the old one";
  EXPECT_EQ(rig.state(), ControllerState::kIdle);
  const core::MachineUnits now = rig.controller().units();
  const core::MachineUnits fresh = core::machine_units(rig.controller().config());
  EXPECT_EQ(now.travel_x_counts, fresh.travel_x_counts);
  EXPECT_EQ(now.travel_x_steps, fresh.travel_x_steps);
  EXPECT_EQ(now.um_s_saturating, fresh.um_s_saturating);
  EXPECT_EQ(now.moves_fit, fresh.moves_fit);
}

TEST(Settings, SetAndSaveAreRefusedDuringAJobAndTakenInFault) {
  Rig rig;
  rig.start(0, 10);
  ASSERT_EQ(rig.state(), ControllerState::kRunning);
  NakReason reason{};
  EXPECT_FALSE(set(rig, SettingId::travel_x_mm, 480, &reason));
  EXPECT_EQ(reason, NakReason::kBadState);
  const uint8_t seq = rig.send(SaveSettingsMsg{});
  EXPECT_EQ(rig.nak(seq).reason, NakReason::kBadState);
  EXPECT_FALSE(rig.controller().settings_saving());
  EXPECT_EQ(get(rig, id_of(SettingId::travel_x_mm)).value, 500) << "GET works in any state";

  rig.machine.set_estop(true);
  rig.step();
  ASSERT_EQ(rig.state(), ControllerState::kFault);
  EXPECT_TRUE(set(rig, SettingId::travel_x_mm, 480));
  EXPECT_GT(save(rig), 2);
  EXPECT_EQ(rig.controller().settings_origin(), SettingsOrigin::kStored);
}

TEST(Settings, TheSaveWritesTheImageAByteAPassWithoutHoldingUpTheLoop) {
  Rig rig;
  ASSERT_TRUE(set(rig, SettingId::travel_x_mm, 480));
  ASSERT_TRUE(set(rig, SettingId::homing_pulloff_um, 3000));
  rig.replies.clear();
  const uint8_t seq = rig.send(SaveSettingsMsg{});
  EXPECT_EQ(rig.ack(seq).acked_seq, seq);
  ASSERT_TRUE(rig.controller().settings_saving()) << "2 ms = 32 passes: not all of the image";
  const StatusMsg during = status(rig);
  EXPECT_TRUE(during.flags & kFlagSettingsSaving) << int(during.flags);
  // The loop keeps answering while the image goes out.
  const uint8_t hb = rig.send(HeartbeatMsg{});
  EXPECT_EQ(rig.ack(hb).acked_seq, hb);
  int ms = 0;
  while (rig.controller().settings_saving() && ms < 100) {
    rig.step();
    ++ms;
  }
  ASSERT_FALSE(rig.controller().settings_saving());
  rig.step(2);  // the STATUS goes out in the next passes, reaches the host with the next tick
  // A byte a pass, 16 passes a millisecond on the simulated board: the image's size in passes.
  EXPECT_GE((ms + 6) * 16, static_cast<int>(kImageSize));
  StatusMsg done{};
  ASSERT_TRUE(rig.pop(&done)) << "a STATUS when the save completes";
  EXPECT_EQ(done.settings_origin, SettingsOrigin::kStored);
  EXPECT_EQ(done.flags & (kFlagSettingsSaving | kFlagSettingsUnsaved), 0);

  std::vector<int32_t> values = default_values();
  values[id_of(SettingId::travel_x_mm)] = 480;
  values[id_of(SettingId::homing_pulloff_um)] = 3000;
  EXPECT_EQ(image_of(rig), image(values)) << "magic, version, count, int32 LE values, CRC LE";
  EXPECT_EQ(rig.machine.eeprom()[kImageAt - 1], 0xFF) << "nothing below the image's address";
  EXPECT_EQ(rig.machine.eeprom()[kImageAt + kImageSize], 0xFF) << "nothing after it";
}

TEST(Settings, ASavedSettingIsLoadedAtTheNextBoot) {
  Rig rig;
  ASSERT_TRUE(set(rig, SettingId::travel_y_mm, 350));
  save(rig);
  ASSERT_TRUE(set(rig, SettingId::travel_x_mm, 450));  // not saved: lost at the reset
  EXPECT_TRUE(rig.controller().settings_unsaved());
  const HelloMsg h = hello_after_reset(rig);
  EXPECT_EQ(h.settings_origin, SettingsOrigin::kStored);
  EXPECT_EQ(h.travel_y_mm, 350);
  EXPECT_EQ(h.travel_x_mm, 500);
  EXPECT_EQ(get(rig, id_of(SettingId::travel_y_mm)).value, 350);
  const StatusMsg s = status(rig);
  EXPECT_EQ(s.settings_origin, SettingsOrigin::kStored);
  EXPECT_EQ(s.flags & (kFlagSettingsSaving | kFlagSettingsUnsaved), 0);
}

TEST(Settings, ABlankEepromGivesTheDefaultsAndSaysSo) {
  Rig rig;
  const HelloMsg h = hello_after_reset(rig);
  EXPECT_EQ(h.settings_origin, SettingsOrigin::kDefaultsBlank);
  EXPECT_EQ(h.settings_count, core::kSettingsCount);
  EXPECT_EQ(status(rig).settings_origin, SettingsOrigin::kDefaultsBlank);
  for (uint8_t id = 0; id < core::kSettingsCount; ++id) {
    EXPECT_EQ(get(rig, id).value, field(ControllerConfig{}, id));
  }
}

TEST(Settings, AnyFlippedByteOfTheImageGivesTheDefaultsAndSaysSo) {
  Rig rig;
  ASSERT_TRUE(set(rig, SettingId::travel_x_mm, 480));
  save(rig);
  const std::vector<uint8_t> saved = image_of(rig);
  for (size_t at = 0; at < kImageSize; ++at) {
    std::vector<uint8_t> bad = saved;
    bad[at] ^= 0x10;
    put_image(rig, bad);
    const HelloMsg h = hello_after_reset(rig);
    EXPECT_EQ(h.settings_origin, SettingsOrigin::kDefaultsCorrupt) << "byte " << at;
    EXPECT_EQ(h.travel_x_mm, 500) << "byte " << at;
  }
  EXPECT_EQ(status(rig).settings_origin, SettingsOrigin::kDefaultsCorrupt);
}

TEST(Settings, AStoredValueOutOfRangeOrAnInconsistentSetIsCorrupt) {
  Rig rig;
  std::vector<int32_t> values = default_values();
  values[id_of(SettingId::link_timeout_ms)] = 5000;  // CRC right, value outside 50 .. 2000
  put_image(rig, image(values));
  EXPECT_EQ(hello_after_reset(rig).settings_origin, SettingsOrigin::kDefaultsCorrupt);
  EXPECT_EQ(rig.controller().config().link_timeout_ms, 500);

  values = default_values();
  values[id_of(SettingId::counts_per_rev)] = 65535;  // each in range, the speeds not
  put_image(rig, image(values));
  EXPECT_EQ(hello_after_reset(rig).settings_origin, SettingsOrigin::kDefaultsCorrupt);

  values = default_values();
  values[id_of(SettingId::travel_x_mm)] = 480;
  put_image(rig, image(values));
  const HelloMsg h = hello_after_reset(rig);
  EXPECT_EQ(h.settings_origin, SettingsOrigin::kStored) << "the same, consistent: taken";
  EXPECT_EQ(h.travel_x_mm, 480);
}

TEST(Settings, AResetDuringASaveLeavesACorruptImageNotAMixedOne) {
  Rig rig;
  ASSERT_TRUE(set(rig, SettingId::travel_x_mm, 480));
  rig.send(SaveSettingsMsg{});
  ASSERT_TRUE(rig.controller().settings_saving());
  const HelloMsg h = hello_after_reset(rig, ResetCause::kExternal);
  EXPECT_FALSE(rig.controller().settings_saving());
  EXPECT_EQ(h.settings_origin, SettingsOrigin::kDefaultsCorrupt);
  EXPECT_EQ(h.travel_x_mm, 500);
}

TEST(Settings, ASetDuringASaveStartsTheImageAgain) {
  Rig rig;
  ASSERT_TRUE(set(rig, SettingId::travel_x_mm, 480));
  rig.send(SaveSettingsMsg{});
  ASSERT_TRUE(rig.controller().settings_saving());
  ASSERT_TRUE(set(rig, SettingId::travel_y_mm, 300));
  while (rig.controller().settings_saving()) rig.step();
  std::vector<int32_t> values = default_values();
  values[id_of(SettingId::travel_x_mm)] = 480;
  values[id_of(SettingId::travel_y_mm)] = 300;
  EXPECT_EQ(image_of(rig), image(values));
  EXPECT_FALSE(rig.controller().settings_unsaved());
}

TEST(Settings, TheDefaultsAreTheConfigTheCoreWasBuiltWith) {
  ControllerConfig config{};
  config.travel_x_mm = 300;
  Rig rig(config);
  EXPECT_EQ(hello_after_reset(rig).travel_x_mm, 300);
  ASSERT_TRUE(set(rig, SettingId::travel_x_mm, 250));
  EXPECT_EQ(hello_after_reset(rig).travel_x_mm, 300) << "an unsaved change is gone at a reset";
}

TEST(Settings, AStretchedLinkWatchdogLeavesTheSettingAsItIs) {
  Rig rig;
  rig.controller().set_link_timeout_scale_q8(5 * 256);  // sealsim --speed 5
  EXPECT_EQ(get(rig, id_of(SettingId::link_timeout_ms)).value, 500);
  save(rig);
  EXPECT_EQ(hello_after_reset(rig).settings_origin, SettingsOrigin::kStored)
      << "the saved image holds 500, inside 50 .. 2000";
  EXPECT_EQ(rig.controller().config().link_timeout_ms, 500);
}

TEST(Settings, PutSettingStoresOnlyValuesInsideTheRange) {
  ControllerConfig c{};
  EXPECT_FALSE(core::put_setting(&c, id_of(SettingId::blend), 2));
  EXPECT_TRUE(c.blend);
  EXPECT_TRUE(core::put_setting(&c, id_of(SettingId::blend), 0));
  EXPECT_FALSE(c.blend);
  EXPECT_TRUE(core::put_setting(&c, id_of(SettingId::stall_pwm), 255));
  EXPECT_EQ(c.stall_pwm, 255);
  EXPECT_FALSE(core::put_setting(&c, id_of(SettingId::max_codes_ahead), 256));
  EXPECT_EQ(c.max_codes_ahead, 4);
  int32_t v = 0;
  EXPECT_FALSE(core::get_setting(c, core::kSettingsCount, &v));
  EXPECT_FALSE(core::put_setting(&c, core::kSettingsCount, 0));
}

}  // namespace
}  // namespace autoseal
