// The machine's settings: the parameter list's values read and written over the protocol
// (GET_SETTING, SET_SETTING, SAVE_SETTINGS) and kept in the EEPROM image (controller.h's
// layout), loaded at boot and written a byte a main-loop pass. Values go to and from the wire's
// int32 through the one list (AUTOSEAL_CONTROLLER_PARAMS): no hand-kept table. One class with
// the other parts (controller.h), split by concern into files.
#include <stddef.h>

#include "autoseal/core/controller.h"
#include "autoseal/core/flash_table.h"
#include "autoseal/crc16.h"

namespace autoseal {
namespace core {

static_assert(kMaxSpeedQ8 == AxisServo::kVelocityClampCounts * 256,
              "in_range()'s speed limit is the servo's velocity clamp");
static_assert(kSettingBodySize == 3 + 4, "SETTING's body as handle_settings writes it");
static_assert(kSettingsCount <= 255 &&
                  Controller::kSettingsEepromAddress + Controller::kSettingsImageSize <= 4096,
              "the settings image fits the count byte and the ATmega2560's 4 KiB EEPROM");

namespace {

// One row per setting, generated from the list: where its field is in ControllerConfig, its
// type, its range. In flash on the AVR (a table in RAM would cost ~220 of its 8 KiB; a switch
// per setting several times that in code).
enum FieldKind : uint8_t { kU8 = 1, kU16 = 2, kI16 = 0x82, kI32 = 0x84 };
template <typename T>
struct Field;
template <>
struct Field<bool> {
  static constexpr FieldKind kKind = kU8;
  static constexpr int32_t kMin = 0, kMax = 1;
};
template <>
struct Field<uint8_t> {
  static constexpr FieldKind kKind = kU8;
  static constexpr int32_t kMin = 0, kMax = 255;
};
template <>
struct Field<uint16_t> {
  static constexpr FieldKind kKind = kU16;
  static constexpr int32_t kMin = 0, kMax = 65535;
};
template <>
struct Field<int16_t> {
  static constexpr FieldKind kKind = kI16;
  static constexpr int32_t kMin = -32768, kMax = 32767;
};
template <>
struct Field<int32_t> {
  static constexpr FieldKind kKind = kI32;
  static constexpr int32_t kMin = -2147483647 - 1, kMax = 2147483647;
};

#define AUTOSEAL_FIELD_FITS(type, name, init, lo, hi, meaning)                      \
  static_assert(lo >= Field<type>::kMin && hi <= Field<type>::kMax && lo <= hi,     \
                #name "'s range inside its type: a value in range is stored exactly"); \
  static_assert(offsetof(ControllerConfig, name) <= 255, #name "'s offset in a byte");    \
  static_assert(lo >= 0 && hi <= 65535, #name "'s range in SettingRow's 16 bits");
AUTOSEAL_CONTROLLER_PARAMS(AUTOSEAL_FIELD_FITS)
#undef AUTOSEAL_FIELD_FITS

struct SettingRow {
  uint8_t offset;
  uint8_t kind;
  uint16_t lo;  // every range is inside 0 .. 65535 (static_assert above): 6 bytes a row
  uint16_t hi;
};

const SettingRow kSettingRows[kSettingsCount] AUTOSEAL_FLASH = {
#define AUTOSEAL_SETTING_ROW(type, name, init, lo, hi, meaning) \
  {offsetof(ControllerConfig, name), Field<type>::kKind, lo, hi},
    AUTOSEAL_CONTROLLER_PARAMS(AUTOSEAL_SETTING_ROW)
#undef AUTOSEAL_SETTING_ROW
};

SettingRow setting_row(uint8_t id) {
  SettingRow row;
  flash_copy(&row, &kSettingRows[id], sizeof row);
  return row;
}

}  // namespace

// The field is read and written as what it is (its kind), through its offset.
__attribute__((noinline)) bool get_setting(const ControllerConfig& c, uint8_t id, int32_t* value) {
  if (id >= kSettingsCount) return false;
  const SettingRow row = setting_row(id);
  const uint8_t* field = reinterpret_cast<const uint8_t*>(&c) + row.offset;
  switch (row.kind) {
    case kU8: *value = *field; break;  // bool too: its bytes are 0 or 1
    case kU16: *value = *reinterpret_cast<const uint16_t*>(field); break;
    case kI16: *value = *reinterpret_cast<const int16_t*>(field); break;
    default: *value = *reinterpret_cast<const int32_t*>(field); break;
  }
  return true;
}

bool put_setting(ControllerConfig* c, uint8_t id, int32_t value) {
  if (id >= kSettingsCount) return false;
  const SettingRow row = setting_row(id);
  if (!within(value, row.lo, row.hi)) return false;  // and so inside the field's type
  uint8_t* field = reinterpret_cast<uint8_t*>(c) + row.offset;
  switch (row.kind) {
    case kU8: *field = static_cast<uint8_t>(value); break;  // a bool's range is 0 .. 1
    case kU16: *reinterpret_cast<uint16_t*>(field) = static_cast<uint16_t>(value); break;
    case kI16: *reinterpret_cast<int16_t*>(field) = static_cast<int16_t>(value); break;
    default: *reinterpret_cast<int32_t*>(field) = value; break;
  }
  return true;
}

namespace {

int32_t read_le32(const uint8_t* p) {
  return static_cast<int32_t>(static_cast<uint32_t>(p[0]) | static_cast<uint32_t>(p[1]) << 8 |
                              static_cast<uint32_t>(p[2]) << 16 | static_cast<uint32_t>(p[3]) << 24);
}

constexpr uint16_t kSettingsValuesEnd = Controller::kSettingsImageSize - 2;

}  // namespace

void Controller::load_settings(const uint8_t* image) {
  save_offset_ = kSettingsImageSize;  // a reset ends any save: what it wrote reads as corrupt
  settings_unsaved_ = false;
  derive_config();
  if (image[0] == 0xFF && image[1] == 0xFF) {
    settings_origin_ = SettingsOrigin::kDefaultsBlank;
    return;
  }
  settings_origin_ = SettingsOrigin::kDefaultsCorrupt;
  if (image[0] != kSettingsMagic0 || image[1] != kSettingsMagic1 ||
      image[2] != AUTOSEAL_SETTINGS_LAYOUT_VERSION || image[3] != kSettingsCount ||
      crc16(image, kSettingsValuesEnd) !=
          static_cast<uint16_t>(image[kSettingsValuesEnd] |
                                static_cast<uint16_t>(image[kSettingsValuesEnd + 1]) << 8)) {
    return;
  }
  ControllerConfig loaded = config_;
  for (uint8_t id = 0; id < kSettingsCount; ++id) {
    if (!put_setting(&loaded, id, read_le32(image + kSettingsHeaderSize + 4 * id))) return;
  }
  if (!consistent(loaded)) return;  // each value was range-checked as it went in: in_range()
  config_ = loaded;
  derive_config();
  settings_origin_ = SettingsOrigin::kStored;
}

void Controller::restore_defaults(const ControllerConfig& defaults) {
  config_ = defaults;
  derive_config();
}

// GET_SETTING, SET_SETTING and SAVE_SETTINGS. Their bodies (messages.h) are read here by hand:
// an id byte and an int32 LE, no decoder instance per type in the firmware's flash.
void Controller::handle_settings(uint8_t type, uint8_t seq) {
  const MessageType message = static_cast<MessageType>(type);
  const uint8_t* body = decoder_.body();
  const size_t expected = message == MessageType::kGetSetting   ? kGetSettingBodySize
                          : message == MessageType::kSetSetting ? kSetSettingBodySize
                                                                : 0;
  NakReason reason = NakReason::kBadLength;
  if (decoder_.body_size() == expected) {
    reason = NakReason::kBadField;
    if (message == MessageType::kGetSetting) {
      SettingMsg reply;
      if (get_setting(config_, body[0], &reply.value)) {
        reply.request_seq = seq;
        reply.id = body[0];
        reply.settings_count = kSettingsCount;
        send(reply);
        return;
      }
    } else if (state_ != ControllerState::kIdle && state_ != ControllerState::kFault) {
      reason = NakReason::kBadState;
    } else if (message == MessageType::kSaveSettings) {
      save_offset_ = 0;  // a save under way starts again: the image is always one config_
      save_crc_ = kCrc16Init;
      send_ack(seq);
      return;
    } else if (set_setting(body[0], read_le32(body + 1))) {
      send_ack(seq);
      return;
    }
  }
  send_nak(seq, reason);
}

// The new value must be inside its range and keep the whole set in_range() (every other value
// was range-checked as it came in, so consistent() is what is left); it takes effect at once.
bool Controller::set_setting(uint8_t id, int32_t value) {
  int32_t old = 0;
  if (!get_setting(config_, id, &old) || !put_setting(&config_, id, value)) return false;
  if (!consistent(config_)) {
    put_setting(&config_, id, old);
    return false;
  }
  derive_ticks();
  units_step_ = 0;  // the machine units in the next service() calls
  settings_unsaved_ = true;
  if (settings_saving()) {
    save_offset_ = 0;  // what is being written is out of date: start the image again
    save_crc_ = kCrc16Init;
  }
  const SettingId setting = static_cast<SettingId>(id);
  if (value != old && (setting == SettingId::counts_per_rev || setting == SettingId::lead_um ||
                       setting == SettingId::step_um)) {
    on_geometry_changed();
  }
  return true;
}

void Controller::on_geometry_changed() {
  // Machine zero in counts means nothing in the new geometry.
  homed_axes_ = 0;
  status_pending_ = true;
}

uint8_t Controller::settings_image_byte(uint16_t offset) const {
  switch (offset) {
    case 0: return kSettingsMagic0;
    case 1: return kSettingsMagic1;
    case 2: return AUTOSEAL_SETTINGS_LAYOUT_VERSION;
    case 3: return kSettingsCount;
    case kSettingsValuesEnd: return static_cast<uint8_t>(save_crc_);
    case kSettingsValuesEnd + 1: return static_cast<uint8_t>(save_crc_ >> 8);
    default: break;
  }
  const uint16_t at = static_cast<uint16_t>(offset - kSettingsHeaderSize);
  int32_t value = 0;
  get_setting(config_, static_cast<uint8_t>(at / 4), &value);
  uint32_t bits = static_cast<uint32_t>(value);
  for (uint8_t i = static_cast<uint8_t>(at % 4); i != 0; --i) bits >>= 8;
  return static_cast<uint8_t>(bits);
}

bool Controller::settings_byte_due(uint16_t* address, uint8_t* value) const {
  if (!settings_saving()) return false;
  *address = static_cast<uint16_t>(kSettingsEepromAddress + save_offset_);
  *value = settings_image_byte(save_offset_);
  return true;
}

void Controller::settings_byte_written() {
  if (!settings_saving()) return;
  if (save_offset_ < kSettingsValuesEnd) {
    save_crc_ = crc16_update(save_crc_, settings_image_byte(save_offset_));
  }
  ++save_offset_;
  if (!settings_saving()) {
    settings_origin_ = SettingsOrigin::kStored;
    settings_unsaved_ = false;
    status_pending_ = true;
  }
}

uint8_t Controller::settings_flags() const {
  return static_cast<uint8_t>((settings_unsaved_ ? kFlagSettingsUnsaved : 0) |
                              (settings_saving() ? kFlagSettingsSaving : 0));
}

}  // namespace core
}  // namespace autoseal
