// Every message: encode -> frame -> streaming decode -> decode_message round trips, and every
// out-of-range field or wrong body size rejected on both the encode and the decode side.
#include "autoseal/messages.h"

#include <gtest/gtest.h>

#include <cstring>
#include <random>
#include <set>
#include <string>
#include <vector>

namespace autoseal {
namespace {

using Bytes = std::vector<uint8_t>;

template <typename M>
Bytes wire_of(const M& m, uint8_t seq = 0x21) {
  Bytes out(kMaxWireFrameSize);
  out.resize(encode_message(m, seq, out.data(), out.size()));
  return out;
}

// Decodes one wire frame into M; returns the DecodeResult (kWrongType when no frame came).
template <typename M>
DecodeResult round_trip(const Bytes& wire, M* out, uint8_t* seq = nullptr) {
  FrameDecoder d;
  for (uint8_t b : wire) {
    if (d.push(b) == FrameStatus::kFrame) {
      if (seq) *seq = d.seq();
      return decode_message(d, out);
    }
  }
  return DecodeResult::kWrongType;
}

// The raw body bytes of a message, to be tampered with.
template <typename M>
Bytes body_of(const M& m) {
  uint8_t body[kMaxBodySize];
  ByteWriter w(body, sizeof body);
  write_body(m, w);
  return Bytes(body, body + w.size());
}

template <typename M>
DecodeResult decode_body(const Bytes& body, M* out) {
  return decode_message(static_cast<uint8_t>(M::kType), body.data(), body.size(), out);
}

HelloMsg sample_hello() {
  HelloMsg m{};
  m.protocol_version = kProtocolVersion;
  m.firmware_major = 1;
  m.firmware_minor = 2;
  m.firmware_patch = 3;
  m.session_id = 0xC0FFEE01;
  m.queue_capacity = 512;
  m.counts_per_step = 480;
  m.step_um = 1250;
  m.max_codes_per_frame = kMaxCodesPerFrame;
  m.reset_cause = ResetCause::kExternal;
  m.previous_session_id = 0x12345678;
  m.previous_done_index = 300;
  m.travel_x_mm = 500;
  m.travel_y_mm = 400;
  m.homing_seek_mm_s = 15;
  m.homing_feed_mm_s = 2;
  m.homing_pulloff_um = 2000;
  m.settings_count = 37;
  m.settings_origin = SettingsOrigin::kDefaultsCorrupt;
  return m;
}

AckMsg sample_ack() {
  return AckMsg{0xC0FFEE01, 7, ControllerState::kRunning, 1000, 900, 412};
}

StatusMsg sample_status() {
  StatusMsg m{};
  m.session_id = 0xC0FFEE01;
  m.state = ControllerState::kHold;
  m.fault = FaultCode::kNone;
  m.hold_reason = HoldReason::kLinkLost;
  m.done_index = 500;
  m.next_index = 800;
  m.end_index = 1016;
  m.position_x_steps = -12;
  m.position_y_steps = 345;
  m.encoder_x = -5760;
  m.encoder_y = 165600;
  m.queue_used = 300;
  m.underruns = 2;
  m.link = {1000, 3, 4, 5, 6, 7, 8};
  m.machine_x_counts = 192000;
  m.machine_y_counts = -768;
  m.inputs = limit_switch_bit(LimitSwitchId::kXMax) | kInputFeedHold;
  m.flags = kFlagHomed | kFlagSettingsUnsaved;
  m.settings_origin = SettingsOrigin::kStored;
  m.job_end = JobEnd::kOperatorAbort;
  return m;
}

CodesMsg codes_of(uint32_t first, const std::vector<int>& values) {
  CodesMsg m{};
  m.first_index = first;
  for (int v : values) EXPECT_TRUE(m.push(direction_code_from_value(static_cast<uint8_t>(v))));
  return m;
}

TEST(Messages, HelloRoundTrip) {
  HelloMsg out{};
  uint8_t seq = 0;
  ASSERT_EQ(round_trip(wire_of(sample_hello(), 0x42), &out, &seq), DecodeResult::kOk);
  EXPECT_EQ(seq, 0x42);
  const HelloMsg in = sample_hello();
  EXPECT_EQ(out.protocol_version, in.protocol_version);
  EXPECT_EQ(out.firmware_minor, 2);
  EXPECT_EQ(out.session_id, in.session_id);
  EXPECT_EQ(out.queue_capacity, 512);
  EXPECT_EQ(out.counts_per_step, 480);
  EXPECT_EQ(out.step_um, 1250);
  EXPECT_EQ(out.max_codes_per_frame, kMaxCodesPerFrame);
  EXPECT_EQ(out.reset_cause, ResetCause::kExternal);
  EXPECT_EQ(out.previous_session_id, 0x12345678u);
  EXPECT_EQ(out.previous_done_index, 300u);
  EXPECT_EQ(out.travel_x_mm, 500);
  EXPECT_EQ(out.travel_y_mm, 400);
  EXPECT_EQ(out.homing_seek_mm_s, 15);
  EXPECT_EQ(out.homing_feed_mm_s, 2);
  EXPECT_EQ(out.homing_pulloff_um, 2000);
  EXPECT_EQ(out.settings_count, 37);
  EXPECT_EQ(out.settings_origin, SettingsOrigin::kDefaultsCorrupt);
}

TEST(Messages, HelloBodyLayoutIsLittleEndian) {
  const Bytes body = body_of(sample_hello());
  const Bytes expected = {kProtocolVersion, 0x01, 0x02, 0x03, 0x01, 0xEE, 0xFF, 0xC0, 0x00, 0x02,
                          0xE0, 0x01, 0xE2, 0x04, 0xF0, 0x02, 0x78, 0x56, 0x34, 0x12,
                          0x2C, 0x01, 0x00, 0x00, 0xF4, 0x01, 0x90, 0x01, 0x0F, 0x00,
                          0x02, 0x00, 0xD0, 0x07, 0x25, 0x02};
  EXPECT_EQ(body, expected);
}

TEST(Messages, AckNakStartRoundTrip) {
  AckMsg ack{};
  ASSERT_EQ(round_trip(wire_of(sample_ack()), &ack), DecodeResult::kOk);
  EXPECT_EQ(ack.session_id, 0xC0FFEE01u);
  EXPECT_EQ(ack.acked_seq, 7);
  EXPECT_EQ(ack.state, ControllerState::kRunning);
  EXPECT_EQ(ack.next_index, 1000u);
  EXPECT_EQ(ack.done_index, 900u);
  EXPECT_EQ(ack.credit, 412);

  NakMsg nak{};
  ASSERT_EQ(round_trip(wire_of(NakMsg{5, 9, NakReason::kGap, 77}), &nak), DecodeResult::kOk);
  EXPECT_EQ(nak.reason, NakReason::kGap);
  EXPECT_EQ(nak.rejected_seq, 9);
  EXPECT_EQ(nak.next_index, 77u);

  StartMsg start{};
  ASSERT_EQ(round_trip(wire_of(StartMsg{100, 1016, 0, 0}), &start), DecodeResult::kOk);
  EXPECT_EQ(start.first_index, 100u);
  EXPECT_EQ(start.end_index, 1016u);
}

TEST(Messages, StatusRoundTrip) {
  StatusMsg out{};
  ASSERT_EQ(round_trip(wire_of(sample_status()), &out), DecodeResult::kOk);
  const StatusMsg in = sample_status();
  EXPECT_EQ(out.state, in.state);
  EXPECT_EQ(out.hold_reason, HoldReason::kLinkLost);
  EXPECT_EQ(out.done_index, 500u);
  EXPECT_EQ(out.next_index, 800u);
  EXPECT_EQ(out.end_index, 1016u);
  EXPECT_EQ(out.position_x_steps, -12);
  EXPECT_EQ(out.position_y_steps, 345);
  EXPECT_EQ(out.encoder_x, -5760);
  EXPECT_EQ(out.encoder_y, 165600);
  EXPECT_EQ(out.queue_used, 300);
  EXPECT_EQ(out.underruns, 2);
  EXPECT_EQ(out.link.frames_ok, 1000);
  EXPECT_EQ(out.link.naks_sent, 6);
  EXPECT_EQ(out.link.uart_overruns, 7);
  EXPECT_EQ(out.link.uart_frame_errors, 8);
  EXPECT_EQ(out.internal_fault, InternalFault::kNone);
}

TEST(Messages, StatusBodyLayoutCarriesTheInternalReasonAndTheUartCounts) {
  StatusMsg m = sample_status();
  m.state = ControllerState::kFault;
  m.fault = FaultCode::kInternal;
  m.internal_fault = InternalFault::kCompletionMismatch;
  m.hold_reason = HoldReason::kNone;
  const Bytes body = body_of(m);
  ASSERT_EQ(body.size(), kStatusBodySize);
  EXPECT_EQ(body[4], 4);  // FAULT
  EXPECT_EQ(body[5], 6);  // kInternal
  EXPECT_EQ(body[6], 4);  // kCompletionMismatch
  EXPECT_EQ(body[7], 0);  // hold_reason
  EXPECT_EQ(body[8], 0xF4);  // done_index 500, little-endian
  EXPECT_EQ(body[9], 0x01);
  EXPECT_EQ((Bytes{body[50], body[51], body[52], body[53]}), (Bytes{7, 0, 8, 0}));
  // The machine position, then detail, inputs, flags, settings origin, job end.
  EXPECT_EQ((Bytes(body.begin() + 54, body.end())),
            (Bytes{0x00, 0xEE, 0x02, 0x00, 0x00, 0xFD, 0xFF, 0xFF, 0, 0x22, 0x09, 0, 3}));
  StatusMsg out{};
  ASSERT_EQ(round_trip(wire_of(m), &out), DecodeResult::kOk);
  EXPECT_EQ(out.internal_fault, InternalFault::kCompletionMismatch);
  EXPECT_EQ(out.machine_x_counts, 192000);
  EXPECT_EQ(out.machine_y_counts, -768);
  EXPECT_EQ(out.inputs, m.inputs);
  EXPECT_EQ(out.flags, m.flags);
  EXPECT_EQ(out.job_end, JobEnd::kOperatorAbort);
}

TEST(Messages, EveryBodyHasTheSizeItsConstantSays) {
  EXPECT_EQ(body_of(sample_hello()).size(), kHelloBodySize);
  EXPECT_EQ(body_of(sample_ack()).size(), kAckBodySize);
  EXPECT_EQ(body_of(NakMsg{5, 9, NakReason::kGap, 77}).size(), kNakBodySize);
  EXPECT_EQ(body_of(sample_status()).size(), kStatusBodySize);
  EXPECT_EQ(body_of(StartMsg{0, 1, 0, 0}).size(), kStartBodySize);
  EXPECT_EQ(body_of(ConnectMsg{}).size(), kEmptyBodySize);
  EXPECT_EQ(body_of(HeartbeatMsg{}).size(), kEmptyBodySize);
  // A STATUS one byte short or long is a length error, not a misread.
  Bytes body = body_of(sample_status());
  StatusMsg out{};
  body.push_back(0);
  EXPECT_EQ(decode_body(body, &out), DecodeResult::kBadLength);
  body.resize(kStatusBodySize - 1);
  EXPECT_EQ(decode_body(body, &out), DecodeResult::kBadLength);
}

TEST(Messages, InternalReasonIsThereExactlyWithAnInternalFault) {
  StatusMsg out{};
  StatusMsg s = sample_status();
  s.state = ControllerState::kFault;
  s.hold_reason = HoldReason::kNone;
  s.fault = FaultCode::kInternal;
  s.internal_fault = InternalFault::kNone;  // an internal fault must say why
  EXPECT_EQ(decode_body(body_of(s), &out), DecodeResult::kBadField);
  s.internal_fault = static_cast<InternalFault>(kInternalFaultCount);
  EXPECT_EQ(decode_body(body_of(s), &out), DecodeResult::kBadField);
  s.fault = FaultCode::kStallX;  // a reason with another fault
  s.internal_fault = InternalFault::kTxRingFull;
  EXPECT_EQ(decode_body(body_of(s), &out), DecodeResult::kBadField);
  for (uint8_t v = 1; v < kInternalFaultCount; ++v) {
    s.fault = FaultCode::kInternal;
    s.internal_fault = static_cast<InternalFault>(v);
    EXPECT_EQ(decode_body(body_of(s), &out), DecodeResult::kOk) << int(v);
  }
}

TEST(Messages, InternalReasonsHaveDistinctWords) {
  std::set<std::string> seen;
  for (uint8_t v = 1; v < kInternalFaultCount; ++v) {
    const auto reason = static_cast<InternalFault>(v);
    const std::string name = internal_fault_name(reason);
    EXPECT_EQ(name.rfind("internal: ", 0), 0u) << name;
    EXPECT_TRUE(seen.insert(name).second) << name;
    EXPECT_EQ(fault_description(FaultCode::kInternal, reason), name);
  }
  EXPECT_STREQ(internal_fault_name(InternalFault::kNone), "none");
  EXPECT_STREQ(fault_description(FaultCode::kStallY, InternalFault::kNone),
               fault_code_name(FaultCode::kStallY));
  EXPECT_STREQ(internal_fault_name(static_cast<InternalFault>(kInternalFaultCount)),
               "internal: unknown reason");
}

TEST(Messages, EmptyMessagesRoundTripAndRefuseABody) {
  auto check = [](auto msg) {
    using M = decltype(msg);
    M out{};
    EXPECT_EQ(round_trip(wire_of(msg), &out), DecodeResult::kOk) << message_type_name(uint8_t(M::kType));
    EXPECT_EQ(decode_body(Bytes{0}, &out), DecodeResult::kBadLength);
  };
  check(ConnectMsg{});
  check(PauseMsg{});
  check(ResumeMsg{});
  check(AbortMsg{});
  check(HeartbeatMsg{});
  check(ClearFaultMsg{});
  check(GetStatusMsg{});
}

TEST(Messages, CodesPackTwoPerByteHighNibbleFirst) {
  const CodesMsg m = codes_of(0x01020304, {3, 3, 2, 3, 4});
  const Bytes body = body_of(m);
  const Bytes expected = {0x04, 0x03, 0x02, 0x01, 5, 0x33, 0x23, 0x40};
  EXPECT_EQ(body, expected);
  CodesMsg out{};
  ASSERT_EQ(round_trip(wire_of(m), &out), DecodeResult::kOk);
  ASSERT_EQ(out.count, 5);
  EXPECT_EQ(out.first_index, 0x01020304u);
  const int want[] = {3, 3, 2, 3, 4};
  for (uint8_t i = 0; i < 5; ++i) EXPECT_EQ(to_value(out.code_at(i)), want[i]);
}

TEST(Messages, CodesRoundTripEveryCountUpToTheMaximum) {
  std::mt19937 rng(5);
  for (int count = 1; count <= kMaxCodesPerFrame; ++count) {
    std::vector<int> values(static_cast<size_t>(count));
    for (auto& v : values) v = static_cast<int>(rng() % 9);
    const CodesMsg m = codes_of(static_cast<uint32_t>(rng()) & 0x7FFFFFFF, values);
    const Bytes wire = wire_of(m);
    ASSERT_FALSE(wire.empty()) << count;
    ASSERT_LE(wire.size(), kMaxWireFrameSize);
    CodesMsg out{};
    ASSERT_EQ(round_trip(wire, &out), DecodeResult::kOk) << count;
    ASSERT_EQ(out.count, count);
    for (uint8_t i = 0; i < out.count; ++i) ASSERT_EQ(to_value(out.code_at(i)), values[i]);
  }
  CodesMsg full = codes_of(0, std::vector<int>(kMaxCodesPerFrame, 2));
  EXPECT_FALSE(full.push(DirectionCode::kNorth)) << "a full frame takes no more codes";
}

TEST(Messages, CodesOutOfRangeFieldsAreRejected) {
  CodesMsg out{};
  Bytes body = body_of(codes_of(10, {1, 2, 3}));
  Bytes bad = body;
  bad[5] = 0x92;  // a 9
  EXPECT_EQ(decode_body(bad, &out), DecodeResult::kBadField);
  bad = body;
  bad[6] = 0x3F;  // padding nibble not zero
  EXPECT_EQ(decode_body(bad, &out), DecodeResult::kBadField);
  bad = body;
  bad[4] = 0;  // count 0
  EXPECT_EQ(decode_body(bad, &out), DecodeResult::kBadField);
  bad = body;
  bad[4] = kMaxCodesPerFrame + 1;
  EXPECT_EQ(decode_body(bad, &out), DecodeResult::kBadField);
  bad = body;
  bad[4] = 5;  // count says 5 codes, 2 bytes hold 4 at most
  EXPECT_EQ(decode_body(bad, &out), DecodeResult::kBadLength);
  bad = body;
  bad.push_back(0);
  EXPECT_EQ(decode_body(bad, &out), DecodeResult::kBadLength);
  EXPECT_EQ(decode_body(Bytes{1, 2, 3}, &out), DecodeResult::kBadLength);
  // Indices that would wrap past 2^32.
  const CodesMsg wrap = codes_of(0xFFFFFFFE, {2, 2, 2});
  EXPECT_FALSE(is_valid(wrap));
  EXPECT_EQ(decode_body(body_of(wrap), &out), DecodeResult::kBadField);
  EXPECT_TRUE(wire_of(wrap).empty()) << "the encoder refuses it too";
}

// The controller checks CODES where the body lies (decode_codes): the same verdict as
// decode_message for every body, broken ones included, and the codes read in place.
TEST(Messages, CodesInPlaceAgreeWithTheCopyingDecode) {
  std::mt19937 rng(11);
  std::vector<Bytes> bodies;
  for (int n = 1; n <= kMaxCodesPerFrame; n += 7) {
    std::vector<int> values(static_cast<size_t>(n));
    for (int& v : values) v = static_cast<int>(rng() % 9);
    bodies.push_back(body_of(codes_of(static_cast<uint32_t>(rng()), values)));
  }
  const size_t valid = bodies.size();
  for (size_t i = 0; i < valid; ++i) {
    for (int k = 0; k < 6; ++k) {
      Bytes bad = bodies[i];
      const size_t at = rng() % bad.size();
      bad[at] = static_cast<uint8_t>(rng());
      bodies.push_back(bad);
      bad.resize(rng() % (bad.size() + 2));
      bodies.push_back(bad);
    }
  }
  bodies.push_back(body_of(codes_of(0xFFFFFFFE, {2, 2, 2})));
  size_t ok = 0;
  for (const Bytes& body : bodies) {
    CodesMsg copied{};
    CodesView in_place{};
    const DecodeResult expected = decode_body(body, &copied);
    ASSERT_EQ(decode_codes(body.data(), body.size(), &in_place), expected);
    if (expected != DecodeResult::kOk) continue;
    ++ok;
    EXPECT_EQ(in_place.first_index, copied.first_index);
    ASSERT_EQ(in_place.count, copied.count);
    EXPECT_EQ(in_place.packed, body.data() + kCodesHeaderSize) << "read where it lies";
    EXPECT_EQ(std::memcmp(in_place.packed, copied.packed, (copied.count + 1u) / 2), 0);
  }
  EXPECT_GE(ok, valid) << "every valid body decodes";
  EXPECT_LT(ok, bodies.size()) << "and the broken ones do not all pass";
}

TEST(Messages, EveryOutOfRangeHelloFieldIsRejected) {
  HelloMsg out{};
  auto with = [](auto change) {
    HelloMsg m = sample_hello();
    change(m);
    return m;
  };
  const std::vector<HelloMsg> bad = {
      with([](HelloMsg& m) { m.session_id = 0; }),
      with([](HelloMsg& m) { m.queue_capacity = 0; }),
      with([](HelloMsg& m) { m.counts_per_step = 0; }),
      with([](HelloMsg& m) { m.step_um = 0; }),
      with([](HelloMsg& m) { m.max_codes_per_frame = 0; }),
      with([](HelloMsg& m) { m.max_codes_per_frame = kMaxCodesPerFrame + 1; }),
      with([](HelloMsg& m) { m.reset_cause = static_cast<ResetCause>(kResetCauseCount); }),
      with([](HelloMsg& m) { m.previous_session_id = 0; }),  // progress of an unknown session
      with([](HelloMsg& m) { m.previous_session_id = m.session_id; }),
  };
  for (const HelloMsg& m : bad) {
    EXPECT_TRUE(wire_of(m).empty());
    EXPECT_EQ(decode_body(body_of(m), &out), DecodeResult::kBadField);
  }
  Bytes body = body_of(sample_hello());
  body.pop_back();
  EXPECT_EQ(decode_body(body, &out), DecodeResult::kBadLength);
}

TEST(Messages, EveryOutOfRangeAckNakStatusStartFieldIsRejected) {
  AckMsg ack = sample_ack();
  ack.state = static_cast<ControllerState>(kControllerStateCount);
  AckMsg ack_out{};
  EXPECT_EQ(decode_body(body_of(ack), &ack_out), DecodeResult::kBadField);
  ack = sample_ack();
  ack.done_index = ack.next_index + 1;  // executed more than received
  EXPECT_EQ(decode_body(body_of(ack), &ack_out), DecodeResult::kBadField);
  ack = sample_ack();
  ack.session_id = 0;
  EXPECT_EQ(decode_body(body_of(ack), &ack_out), DecodeResult::kBadField);

  NakMsg nak_out{};
  EXPECT_EQ(decode_body(body_of(NakMsg{1, 0, static_cast<NakReason>(0), 0}), &nak_out),
            DecodeResult::kBadField);
  EXPECT_EQ(decode_body(body_of(NakMsg{1, 0, static_cast<NakReason>(kNakReasonCount), 0}), &nak_out),
            DecodeResult::kBadField);

  StatusMsg status_out{};
  StatusMsg s = sample_status();
  s.fault = static_cast<FaultCode>(kFaultCodeCount);
  EXPECT_EQ(decode_body(body_of(s), &status_out), DecodeResult::kBadField);
  s = sample_status();
  s.hold_reason = static_cast<HoldReason>(kHoldReasonCount);
  EXPECT_EQ(decode_body(body_of(s), &status_out), DecodeResult::kBadField);
  s = sample_status();
  s.state = ControllerState::kFault;  // FAULT without a fault code
  EXPECT_EQ(decode_body(body_of(s), &status_out), DecodeResult::kBadField);
  s.fault = FaultCode::kStallX;
  EXPECT_EQ(decode_body(body_of(s), &status_out), DecodeResult::kOk);

  StartMsg start_out{};
  EXPECT_EQ(decode_body(body_of(StartMsg{10, 10, 0, 0}), &start_out), DecodeResult::kBadField);
  EXPECT_EQ(decode_body(body_of(StartMsg{11, 10, 0, 0}), &start_out), DecodeResult::kBadField);
  EXPECT_EQ(decode_body(Bytes(7, 0), &start_out), DecodeResult::kBadLength);
}

TEST(Messages, WrongTypeIsReportedNotMisread) {
  AckMsg out{};
  const Bytes body = body_of(sample_hello());
  EXPECT_EQ(decode_message(static_cast<uint8_t>(MessageType::kHello), body.data(), body.size(), &out),
            DecodeResult::kWrongType);
}

TEST(Messages, TypeRangesAndNames) {
  for (int t = 0; t < 256; ++t) {
    const auto type = static_cast<uint8_t>(t);
    const bool host = t >= 0x01 && t <= 0x0F;
    const bool controller = t >= 0x81 && t <= 0x85;
    EXPECT_EQ(is_host_message(type), host) << t;
    EXPECT_EQ(is_controller_message(type), controller) << t;
    EXPECT_EQ(std::strcmp(message_type_name(type), "UNKNOWN") != 0, host || controller) << t;
  }
}

TEST(Messages, MachineCommandsRoundTrip) {
  HomeMsg home{};
  ASSERT_EQ(round_trip(wire_of(HomeMsg{kHomeX | kHomeY}), &home), DecodeResult::kOk);
  EXPECT_EQ(home.axes, kHomeX | kHomeY);

  MoveToMsg move{};
  ASSERT_EQ(round_trip(wire_of(MoveToMsg{192000, -5, 20000}), &move), DecodeResult::kOk);
  EXPECT_EQ(move.x_counts, 192000);
  EXPECT_EQ(move.y_counts, -5);
  EXPECT_EQ(move.speed_um_s, 20000u);

  JogMsg jog{};
  ASSERT_EQ(round_trip(wire_of(JogMsg{-1, 1, 5000, 1}), &jog), DecodeResult::kOk);
  EXPECT_EQ(jog.dx_counts, -1);
  EXPECT_EQ(jog.dy_counts, 1);
  EXPECT_EQ(jog.speed_um_s, 5000u);
  EXPECT_EQ(jog.continuous, 1);

  StartMsg start{};
  ASSERT_EQ(round_trip(wire_of(StartMsg{3, 10, 40, -2}), &start), DecodeResult::kOk);
  EXPECT_EQ(start.start_x_steps, 40);
  EXPECT_EQ(start.start_y_steps, -2);

  SetSettingMsg set{};
  ASSERT_EQ(round_trip(wire_of(SetSettingMsg{12, -70000}), &set), DecodeResult::kOk);
  EXPECT_EQ(set.id, 12);
  EXPECT_EQ(set.value, -70000);

  GetSettingMsg get{};
  ASSERT_EQ(round_trip(wire_of(GetSettingMsg{7}), &get), DecodeResult::kOk);
  EXPECT_EQ(get.id, 7);

  SettingMsg setting{};
  ASSERT_EQ(round_trip(wire_of(SettingMsg{0x31, 7, 37, 480}), &setting), DecodeResult::kOk);
  EXPECT_EQ(setting.request_seq, 0x31);
  EXPECT_EQ(setting.value, 480);

  SaveSettingsMsg save{};
  EXPECT_EQ(round_trip(wire_of(SaveSettingsMsg{}), &save), DecodeResult::kOk);
}

TEST(Messages, MachineCommandsRefuseWhatTheyCannotMean) {
  HomeMsg home{};
  EXPECT_EQ(decode_body(Bytes{0x00}, &home), DecodeResult::kBadField);  // no axis
  EXPECT_EQ(decode_body(Bytes{0x04}, &home), DecodeResult::kBadField);  // no such axis
  EXPECT_EQ(encode_message(HomeMsg{0}, 1, nullptr, 0), 0u);
  JogMsg jog{};
  Bytes body = body_of(JogMsg{1, 0, 0, 1});
  body.back() = 2;  // neither relative nor continuous
  EXPECT_EQ(decode_body(body, &jog), DecodeResult::kBadField);
  SettingMsg setting{};
  EXPECT_EQ(decode_body(body_of(SettingMsg{1, 37, 37, 0}), &setting), DecodeResult::kBadField);
  EXPECT_EQ(decode_body(Bytes{1, 2, 3}, &setting), DecodeResult::kBadLength);
  EXPECT_EQ(body_of(HomeMsg{kHomeY}).size(), kHomeBodySize);
  EXPECT_EQ(body_of(MoveToMsg{}).size(), kMoveToBodySize);
  EXPECT_EQ(body_of(JogMsg{}).size(), kJogBodySize);
  EXPECT_EQ(body_of(GetSettingMsg{}).size(), kGetSettingBodySize);
  EXPECT_EQ(body_of(SetSettingMsg{}).size(), kSetSettingBodySize);
  EXPECT_EQ(body_of(SettingMsg{0, 0, 1, 0}).size(), kSettingBodySize);
}

TEST(Messages, StatusDetailFitsItsFault) {
  StatusMsg m = sample_status();
  m.state = ControllerState::kFault;
  m.fault = FaultCode::kLimit;
  m.fault_detail = static_cast<uint8_t>(LimitSwitchId::kYMax);
  StatusMsg out{};
  ASSERT_EQ(decode_body(body_of(m), &out), DecodeResult::kOk);
  EXPECT_STREQ(fault_description(out.fault, out.internal_fault, out.fault_detail),
               "limit switch Y-max pressed");
  m.fault_detail = kLimitSwitchIdCount;  // no such switch
  EXPECT_EQ(decode_body(body_of(m), &out), DecodeResult::kBadField);
  m.fault = FaultCode::kHomingFailed;
  m.fault_detail = 0;  // homing failed says how
  EXPECT_EQ(decode_body(body_of(m), &out), DecodeResult::kBadField);
  m.fault_detail = static_cast<uint8_t>(HomingFailure::kYStuck);
  ASSERT_EQ(decode_body(body_of(m), &out), DecodeResult::kOk);
  EXPECT_STREQ(fault_description(out.fault, out.internal_fault, out.fault_detail),
               "homing failed: Y-min switch did not release");
  m.fault = FaultCode::kStallX;  // a fault without a detail carries 0
  EXPECT_EQ(decode_body(body_of(m), &out), DecodeResult::kBadField);
  m.fault_detail = 0;
  m.flags = 0x20;  // an undefined flag
  EXPECT_EQ(decode_body(body_of(m), &out), DecodeResult::kBadField);
  m.flags = kFlagHomed | kFlagNozzleDown;
  m.job_end = static_cast<JobEnd>(kJobEndCount);
  EXPECT_EQ(decode_body(body_of(m), &out), DecodeResult::kBadField);
}

TEST(Messages, EncodeRefusesASmallBuffer) {
  uint8_t out[8];
  EXPECT_EQ(encode_message(sample_status(), 1, out, sizeof out), 0u);
}

}  // namespace
}  // namespace autoseal
