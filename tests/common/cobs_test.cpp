// COBS against the domain note's vectors (each shown there with its 0x00 delimiter, which
// cobs_encode leaves to the frame layer), the 254/255-byte boundaries, and inputs that must fail.
#include "autoseal/cobs.h"

#include <gtest/gtest.h>

#include <random>
#include <vector>

namespace autoseal {
namespace {

using Bytes = std::vector<uint8_t>;

Bytes encode(const Bytes& in) {
  Bytes out(cobs_max_encoded_size(in.size()));
  const size_t n = cobs_encode(in.data(), in.size(), out.data(), out.size());
  out.resize(n);
  return out;
}

bool decode(const Bytes& in, Bytes* out) {
  out->assign(in.size() + 1, 0xAA);
  const long n = cobs_decode(in.data(), in.size(), out->data(), out->size());
  if (n < 0) return false;
  out->resize(static_cast<size_t>(n));
  return true;
}

Bytes range(int from, int to) {
  Bytes b;
  for (int v = from; v <= to; ++v) b.push_back(static_cast<uint8_t>(v));
  return b;
}

struct Vector {
  Bytes raw;
  Bytes encoded;
};

std::vector<Vector> domain_vectors() {
  std::vector<Vector> v = {
      {{0x00}, {0x01, 0x01}},
      {{0x00, 0x00}, {0x01, 0x01, 0x01}},
      {{0x11, 0x22, 0x00, 0x33}, {0x03, 0x11, 0x22, 0x02, 0x33}},
      {{0x11, 0x22, 0x33, 0x44}, {0x05, 0x11, 0x22, 0x33, 0x44}},
      {{0x11, 0x00, 0x00, 0x00}, {0x02, 0x11, 0x01, 0x01, 0x01}},
  };
  Bytes e254 = {0xFF};
  const Bytes r254 = range(0x01, 0xFE);
  e254.insert(e254.end(), r254.begin(), r254.end());
  v.push_back({r254, e254});
  Bytes e255 = e254;
  e255.push_back(0x02);
  e255.push_back(0xFF);
  v.push_back({range(0x01, 0xFF), e255});
  return v;
}

TEST(Cobs, DomainNoteVectorsEncode) {
  for (const Vector& v : domain_vectors()) {
    EXPECT_EQ(encode(v.raw), v.encoded) << "raw size " << v.raw.size();
  }
}

TEST(Cobs, DomainNoteVectorsDecode) {
  for (const Vector& v : domain_vectors()) {
    Bytes out;
    ASSERT_TRUE(decode(v.encoded, &out)) << "raw size " << v.raw.size();
    EXPECT_EQ(out, v.raw);
  }
}

TEST(Cobs, WorstCaseSizeIsNPlusOnePlusNOver254) {
  EXPECT_EQ(cobs_max_encoded_size(0), 1u);
  EXPECT_EQ(cobs_max_encoded_size(254), 256u);
  EXPECT_EQ(cobs_max_encoded_size(508), 511u);
  for (size_t n : {size_t{1}, size_t{253}, size_t{254}, size_t{255}, size_t{600}}) {
    const Bytes worst(n, 0x42);  // no zeros: the most code bytes
    EXPECT_LE(encode(worst).size(), cobs_max_encoded_size(n)) << n;
  }
}

TEST(Cobs, EncodeRefusesASmallBuffer) {
  const Bytes in = {1, 2, 3};
  uint8_t out[3];
  EXPECT_EQ(cobs_encode(in.data(), in.size(), out, sizeof out), 0u);
}

TEST(Cobs, EncodedOutputNeverHoldsZero) {
  std::mt19937 rng(7);
  for (int trial = 0; trial < 500; ++trial) {
    Bytes in(rng() % 700);
    for (auto& b : in) b = static_cast<uint8_t>(rng() % 4 == 0 ? 0 : rng());
    for (uint8_t b : encode(in)) ASSERT_NE(b, 0);
  }
}

TEST(Cobs, RandomRoundTrips) {
  std::mt19937 rng(42);
  for (int trial = 0; trial < 3000; ++trial) {
    Bytes in(rng() % 600);
    const int zero_odds = 1 + static_cast<int>(rng() % 8);
    for (auto& b : in) b = (static_cast<int>(rng() % 8) < zero_odds) ? 0 : static_cast<uint8_t>(rng());
    Bytes out;
    ASSERT_TRUE(decode(encode(in), &out));
    ASSERT_EQ(out, in);
  }
}

TEST(Cobs, InputsThatMustFailToDecode) {
  Bytes out;
  EXPECT_FALSE(decode({0x00}, &out)) << "a zero inside a frame";
  EXPECT_FALSE(decode({0x03, 0x11, 0x00}, &out)) << "zero where data was promised";
  EXPECT_FALSE(decode({0x05, 0x11, 0x22}, &out)) << "code byte runs past the end";
  EXPECT_FALSE(decode({0xFF, 0x01}, &out)) << "0xFF block cut short";
}

TEST(Cobs, DecodeRefusesASmallBuffer) {
  const Bytes encoded = encode(range(1, 50));
  uint8_t out[10];
  EXPECT_LT(cobs_decode(encoded.data(), encoded.size(), out, sizeof out), 0);
}

}  // namespace
}  // namespace autoseal
