// The streaming frame decoder fed one byte at a time, as the firmware's main loop feeds it.
#include "autoseal/frame.h"

#include <gtest/gtest.h>

#include <random>
#include <vector>

#include "autoseal/crc16.h"

namespace autoseal {
namespace {

using Bytes = std::vector<uint8_t>;

Bytes frame(uint8_t type, uint8_t seq, const Bytes& body) {
  Bytes out(kMaxWireFrameSize);
  const size_t n = encode_frame(type, seq, body.data(), body.size(), out.data(), out.size());
  out.resize(n);
  return out;
}

struct Decoded {
  uint8_t type;
  uint8_t seq;
  Bytes body;
};

// Feeds every byte; collects good frames and counts the rejected ones.
struct Feed {
  std::vector<Decoded> frames;
  std::vector<FrameStatus> errors;
  void operator()(FrameDecoder& d, const Bytes& wire) {
    for (uint8_t b : wire) {
      const FrameStatus s = d.push(b);
      if (s == FrameStatus::kFrame) {
        frames.push_back({d.type(), d.seq(), Bytes(d.body(), d.body() + d.body_size())});
      } else if (s != FrameStatus::kPending) {
        errors.push_back(s);
      }
    }
  }
};

TEST(Frame, KnownBytesOfAHeartbeat) {
  // HEARTBEAT (0x07), seq 0x05, empty body: raw 07 05 00 F9 B6 (CRC 0xB6F9, little-endian);
  // COBS turns the zero length byte into a block boundary. docs/protocol.md shows this example.
  const uint8_t raw[] = {0x07, 0x05, 0x00};
  EXPECT_EQ(crc16(raw, 3), 0xB6F9);
  const Bytes expected = {0x03, 0x07, 0x05, 0x03, 0xF9, 0xB6, 0x00};
  EXPECT_EQ(frame(0x07, 0x05, {}), expected);
}

TEST(Frame, RoundTripEveryBodySize) {
  std::mt19937 rng(1);
  for (size_t size = 0; size <= kMaxBodySize; ++size) {
    Bytes body(size);
    for (auto& b : body) b = static_cast<uint8_t>(rng() % 3 == 0 ? 0 : rng());
    FrameDecoder d;
    Feed feed;
    feed(d, frame(0x03, static_cast<uint8_t>(size), body));
    ASSERT_EQ(feed.frames.size(), 1u) << size;
    EXPECT_TRUE(feed.errors.empty());
    EXPECT_EQ(feed.frames[0].type, 0x03);
    EXPECT_EQ(feed.frames[0].seq, static_cast<uint8_t>(size));
    EXPECT_EQ(feed.frames[0].body, body);
  }
}

TEST(Frame, ThousandsOfRandomRoundTripsBackToBack) {
  std::mt19937 rng(99);
  FrameDecoder d;
  Feed feed;
  std::vector<Decoded> sent;
  for (int i = 0; i < 5000; ++i) {
    Bytes body(rng() % (kMaxBodySize + 1));
    for (auto& b : body) b = static_cast<uint8_t>(rng());
    const auto type = static_cast<uint8_t>(rng());
    const auto seq = static_cast<uint8_t>(i);
    sent.push_back({type, seq, body});
    feed(d, frame(type, seq, body));
  }
  ASSERT_EQ(feed.frames.size(), sent.size());
  EXPECT_TRUE(feed.errors.empty());
  for (size_t i = 0; i < sent.size(); ++i) {
    EXPECT_EQ(feed.frames[i].type, sent[i].type);
    EXPECT_EQ(feed.frames[i].seq, sent[i].seq);
    EXPECT_EQ(feed.frames[i].body, sent[i].body);
  }
}

TEST(Frame, EncoderRefusesOversizeBodyAndSmallBuffer) {
  Bytes body(kMaxBodySize + 1, 1);
  uint8_t out[kMaxWireFrameSize + 10];
  EXPECT_EQ(encode_frame(1, 1, body.data(), body.size(), out, sizeof out), 0u);
  EXPECT_EQ(encode_frame(1, 1, body.data(), 10, out, 12), 0u);
  EXPECT_GT(encode_frame(1, 1, body.data(), kMaxBodySize, out, kMaxWireFrameSize), 0u);
}

TEST(Frame, RejectsBadCrc) {
  Bytes wire = frame(0x07, 1, {1, 2, 3});
  wire[2] ^= 0x10;  // a data byte (not a code byte, not the delimiter)
  FrameDecoder d;
  Feed feed;
  feed(d, wire);
  EXPECT_TRUE(feed.frames.empty());
  ASSERT_EQ(feed.errors.size(), 1u);
  EXPECT_EQ(feed.errors[0], FrameStatus::kBadCrc);
}

TEST(Frame, RejectsTooShortAndBadLength) {
  FrameDecoder d;
  Feed feed;
  feed(d, {0x03, 0x07, 0x05, 0x00});  // 2 decoded bytes
  // A frame whose len byte says 2 but the body holds 1: CRC valid over what is there.
  Bytes raw = {0x07, 0x01, 0x02, 0xAA};
  const uint16_t crc = crc16(raw.data(), raw.size());
  raw.push_back(static_cast<uint8_t>(crc));
  raw.push_back(static_cast<uint8_t>(crc >> 8));
  Bytes enc(cobs_max_encoded_size(raw.size()));
  enc.resize(cobs_encode(raw.data(), raw.size(), enc.data(), enc.size()));
  enc.push_back(0);
  feed(d, enc);
  ASSERT_EQ(feed.errors.size(), 2u);
  EXPECT_EQ(feed.errors[0], FrameStatus::kTooShort);
  EXPECT_EQ(feed.errors[1], FrameStatus::kBadLength);
}

TEST(Frame, OverlongInputNeverOverrunsAndIsReportedOnce) {
  FrameDecoder d;
  Feed feed;
  Bytes garbage(5000, 0x55);  // no delimiter for a long time
  feed(d, garbage);
  EXPECT_TRUE(feed.errors.empty());
  feed(d, {0x00});
  ASSERT_EQ(feed.errors.size(), 1u);
  EXPECT_EQ(feed.errors[0], FrameStatus::kTooLong);
  feed(d, frame(0x01, 2, {9}));
  ASSERT_EQ(feed.frames.size(), 1u);
  EXPECT_EQ(feed.frames[0].body, Bytes{9});
}

TEST(Frame, TruncatedCobsBlockIsRejected) {
  FrameDecoder d;
  Feed feed;
  feed(d, {0x09, 0x01, 0x02, 0x00});  // promised 8 data bytes, got 2
  ASSERT_EQ(feed.errors.size(), 1u);
  EXPECT_EQ(feed.errors[0], FrameStatus::kBadCobs);
}

TEST(Frame, EmptyFramesAreIgnored) {
  FrameDecoder d;
  Feed feed;
  feed(d, {0x00, 0x00, 0x00});
  EXPECT_TRUE(feed.errors.empty());
  EXPECT_TRUE(feed.frames.empty());
}

TEST(Frame, GarbageTruncatedAndCorruptFramesBetweenGoodOnes) {
  std::mt19937 rng(2024);
  FrameDecoder d;
  Feed feed;
  std::vector<Decoded> good;
  int bad = 0;
  for (int i = 0; i < 2000; ++i) {
    Bytes body(rng() % 60);
    for (auto& b : body) b = static_cast<uint8_t>(rng());
    const auto seq = static_cast<uint8_t>(i);
    Bytes wire = frame(0x03, seq, body);
    switch (rng() % 5) {
      case 0: {  // random garbage, then a delimiter, before the good frame
        Bytes junk(1 + rng() % 40);
        for (auto& b : junk) b = static_cast<uint8_t>(1 + rng() % 255);
        junk.push_back(0);
        feed(d, junk);
        ++bad;
        break;
      }
      case 1: {  // a truncated frame: cut before its delimiter, then the delimiter
        Bytes cut(wire.begin(), wire.begin() + static_cast<long>(1 + rng() % (wire.size() - 2)));
        cut.push_back(0);
        feed(d, cut);
        ++bad;
        break;
      }
      case 2: {  // a corrupted copy: one non-zero byte changed to another non-zero value
        Bytes broken = wire;
        const size_t at = rng() % (broken.size() - 1);
        broken[at] = static_cast<uint8_t>(broken[at] == 0xFF ? 0xFE : broken[at] + 1);
        feed(d, broken);
        ++bad;
        break;
      }
      default:
        break;
    }
    good.push_back({0x03, seq, body});
    feed(d, wire);
  }
  ASSERT_EQ(feed.frames.size(), good.size());
  for (size_t i = 0; i < good.size(); ++i) {
    ASSERT_EQ(feed.frames[i].seq, good[i].seq) << i;
    ASSERT_EQ(feed.frames[i].body, good[i].body) << i;
  }
  // A rejected frame is reported as an error; random garbage may also be a short valid-looking
  // COBS block, but it never passes the CRC (2000 tries: a 1/65536 chance each is not expected).
  EXPECT_EQ(static_cast<int>(feed.errors.size()), bad);
}

}  // namespace
}  // namespace autoseal
