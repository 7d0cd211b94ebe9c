// The integer helpers of the core's fixed-point math (Q8 = 1/256 count), each defined for its
// whole input range: magnitudes saturate at INT32_MIN instead of overflowing, and division by a
// power of two truncates toward zero for every int32_t. Main loop and host alike; no <avr/...>.
// min32, max32, clamp32, abs32, magnitude_exceeds and div_pow2 are out of line (noinline): the
// core calls them all over, and on the AVR each inlined copy of their 32-bit compares is 20 to 40
// bytes of flash; a call costs a few cycles.
#ifndef AUTOSEAL_CORE_FIXED_POINT_H
#define AUTOSEAL_CORE_FIXED_POINT_H

#include <stdint.h>

namespace autoseal {
namespace core {

__attribute__((noinline)) inline int32_t min32(int32_t a, int32_t b) { return a < b ? a : b; }
__attribute__((noinline)) inline int32_t max32(int32_t a, int32_t b) { return a > b ? a : b; }
__attribute__((noinline)) inline int32_t clamp32(int32_t v, int32_t lo, int32_t hi) {
  return v < lo ? lo : (v > hi ? hi : v);
}

// |v|, saturated: abs32(INT32_MIN) is INT32_MAX (its true magnitude, 2^31, has no int32_t).
__attribute__((noinline)) inline int32_t abs32(int32_t v) {
  return v >= 0 ? v : (v == INT32_MIN ? INT32_MAX : -v);
}

// |v| as unsigned, exact for every v (INT32_MIN gives 2^31): as cheap as a negation.
inline uint32_t magnitude32(int32_t v) {
  const uint32_t u = static_cast<uint32_t>(v);
  return v < 0 ? 0u - u : u;
}

// |v| > limit, for every v and every limit >= 0: the core's limit checks.
__attribute__((noinline)) inline bool magnitude_exceeds(int32_t v, int32_t limit) {
  return magnitude32(v) > static_cast<uint32_t>(limit);
}

// x / 2^bits, truncating toward zero like `/`, for every int32_t, as shifts: the AVR has no
// divider, and avr-gcc calls a ~600-cycle library routine for a signed 32-bit division even by a
// power of two. A negative x is biased by 2^bits - 1 (which cannot overflow) before the
// arithmetic right shift (GCC shifts signed values arithmetically; C++20 requires it).
template <int bits>
__attribute__((noinline)) inline int32_t div_pow2(int32_t x) {
  static_assert(bits > 0 && bits < 31, "a shift of 1..30 bits");
  const int32_t bias = (x >> 31) & ((int32_t{1} << bits) - 1);
  return (x + bias) >> bits;
}

// Adds one to an event counter that sticks at its maximum instead of wrapping.
inline void count_saturated(uint16_t* counter) {
  if (*counter != UINT16_MAX) ++*counter;
}

}  // namespace core
}  // namespace autoseal

#endif  // AUTOSEAL_CORE_FIXED_POINT_H
