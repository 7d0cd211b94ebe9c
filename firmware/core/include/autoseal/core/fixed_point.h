// The integer helpers of the core's fixed-point math (Q8 = 1/256 count), each defined for its
// whole input range: magnitudes saturate at INT32_MIN instead of overflowing, and division by a
// power of two truncates toward zero for every int32_t. Main loop and host alike; no <avr/...>.
#ifndef AUTOSEAL_CORE_FIXED_POINT_H
#define AUTOSEAL_CORE_FIXED_POINT_H

#include <stdint.h>

namespace autoseal {
namespace core {

inline int32_t min32(int32_t a, int32_t b) { return a < b ? a : b; }
inline int32_t max32(int32_t a, int32_t b) { return a > b ? a : b; }
inline int32_t clamp32(int32_t v, int32_t lo, int32_t hi) { return v < lo ? lo : (v > hi ? hi : v); }

// |v|, saturated: abs32(INT32_MIN) is INT32_MAX (its true magnitude, 2^31, has no int32_t).
inline int32_t abs32(int32_t v) { return v < 0 ? -v : v; }
inline int16_t abs16(int16_t v) { return static_cast<int16_t>(v < 0 ? -v : v); }

// x / 2^bits, truncating toward zero like `/`, for every int32_t, as shifts: the AVR has no
// divider, and avr-gcc calls a ~600-cycle library routine for a signed 32-bit division even by a
// power of two. A negative x is biased by 2^bits - 1 (which cannot overflow) before the
// arithmetic right shift (GCC shifts signed values arithmetically; C++20 requires it).
template <int bits>
inline int32_t div_pow2(int32_t x) {
  return x >= 0 ? (x >> bits) : -((-x) >> bits);
}

// Adds one to an event counter that sticks at its maximum instead of wrapping.
inline void count_saturated(uint16_t* counter) {
  if (*counter != UINT16_MAX) ++*counter;
}

}  // namespace core
}  // namespace autoseal

#endif  // AUTOSEAL_CORE_FIXED_POINT_H
