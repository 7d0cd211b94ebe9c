#include "autoseal/sim/fault_injector.h"

#include <algorithm>

namespace autoseal::sim {

void FaultInjector::process(const uint8_t* in, size_t size, std::vector<uint8_t>& out) {
  for (size_t i = 0; i < size; ++i) {
    ++counts_.bytes;
    uint8_t byte = in[i];
    if (chance(rates_.drop)) {
      ++counts_.dropped;
      continue;
    }
    if (chance(rates_.corrupt)) {
      ++counts_.corrupted;
      byte = static_cast<uint8_t>(byte ^ (1u << std::uniform_int_distribution<int>(0, 7)(random_)));
    }
    out.push_back(byte);
    if (chance(rates_.duplicate)) {
      ++counts_.duplicated;
      out.push_back(byte);
    }
  }
}

void FaultInjector::tick(double seconds, std::vector<uint8_t>& out) {
  if (seconds <= 0 || !chance(std::min(1.0, rates_.garbage_per_s * seconds))) return;
  ++counts_.bursts;
  std::uniform_int_distribution<int> byte(0, 255);
  for (uint32_t i = 0; i < rates_.garbage_bytes; ++i) out.push_back(static_cast<uint8_t>(byte(random_)));
}

}  // namespace autoseal::sim
