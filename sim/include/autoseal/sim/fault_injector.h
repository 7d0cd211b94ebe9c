// Byte-level faults on one direction of sealsim's link, for tests of the protocol's recovery:
// corrupted bytes (one random bit flipped), dropped bytes, duplicated bytes, and bursts of random
// garbage. Deterministic for a given seed and clock.
#pragma once

#include <cstdint>
#include <random>
#include <vector>

namespace autoseal::sim {

struct FaultRates {
  double corrupt = 0;        // probability per byte
  double drop = 0;           // probability per byte
  double duplicate = 0;      // probability per byte
  double garbage_per_s = 0;  // bursts per wall-clock second (independent of --speed)
  uint32_t garbage_bytes = 16;
  bool any() const { return corrupt > 0 || drop > 0 || duplicate > 0 || garbage_per_s > 0; }
};

struct FaultCounts {
  uint64_t bytes = 0;
  uint64_t corrupted = 0;
  uint64_t dropped = 0;
  uint64_t duplicated = 0;
  uint64_t bursts = 0;
};

class FaultInjector {
 public:
  FaultInjector(const FaultRates& rates, uint64_t seed) : rates_(rates), random_(seed) {}

  // Passes `in` through the faults, appending to `out`.
  void process(const uint8_t* in, size_t size, std::vector<uint8_t>& out);
  // `seconds` of wall-clock time have passed since the last call: maybe a garbage burst (at most
  // one per call; callers call far more often than bursts come), appended to `out`.
  void tick(double seconds, std::vector<uint8_t>& out);
  const FaultCounts& counts() const { return counts_; }

 private:
  bool chance(double p) { return p > 0 && std::uniform_real_distribution<double>(0, 1)(random_) < p; }

  FaultRates rates_;
  std::mt19937_64 random_;
  FaultCounts counts_;
};

}  // namespace autoseal::sim
