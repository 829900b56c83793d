// Internal to core (not installed): how the extractor's pixel loops are compiled, and the
// vectorisable exp they use.
// Each loop marked ASTRODECK_PIXEL_LOOP is built twice, for AVX2 and for the x86-64
// baseline, and the dynamic loader picks one for the CPU it runs on (GCC's target_clones:
// one binary for every ship computer). AVX2 without FMA changes only the vector width, not
// the arithmetic (no fused multiply-adds, the same lane order in every sum), so both clones
// give bit-identical results. On a whole frame the AVX2 clones save about a sixth.
// Sanitizer builds and other compilers get the plain function.
#pragma once

#include <algorithm>
#include <cstdint>
#include <cstring>

#if defined(__GNUC__) && !defined(__clang__) && defined(__x86_64__) && !defined(__SANITIZE_ADDRESS__)
#define ASTRODECK_PIXEL_LOOP __attribute__((target_clones("avx2", "default")))
#else
#define ASTRODECK_PIXEL_LOOP
#endif

// A small function a pixel loop calls per element: inlined, so the loop stays one vectorisable
// body.
#if defined(__GNUC__)
#define ASTRODECK_INLINE inline __attribute__((always_inline))
#else
#define ASTRODECK_INLINE inline
#endif

namespace astrodeck::detail {

// exp(x) for x <= 0, in a form that vectorises (the library's exp is a call): x = n ln2 + r
// with |r| <= ln2 / 2 (Cody and Waite's two-part ln2), e^r by its Taylor series to r^12
// (truncation < 2e-16 relative), and 2^n written into the exponent bits. Within 2 ulp of the
// library's; below -700 it returns e^-700 (1e-304).
ASTRODECK_INLINE double ExpNonPositive(double x) {
  constexpr double kLog2e = 1.4426950408889634074;
  constexpr double kLn2Hi = 6.93147180369123816490e-01, kLn2Lo = 1.90821492927058770002e-10;
  constexpr double kRound = 6755399441055744.0;  // 1.5 * 2^52: adding it rounds to an integer
  x = std::max(x, -700.0);
  const double shifted = x * kLog2e + kRound;
  const double n = shifted - kRound;
  const double r = (x - n * kLn2Hi) - n * kLn2Lo;
  double p = 1.0 / 479001600.0;  // 1 / 12!
  p = p * r + 1.0 / 39916800.0;
  p = p * r + 1.0 / 3628800.0;
  p = p * r + 1.0 / 362880.0;
  p = p * r + 1.0 / 40320.0;
  p = p * r + 1.0 / 5040.0;
  p = p * r + 1.0 / 720.0;
  p = p * r + 1.0 / 120.0;
  p = p * r + 1.0 / 24.0;
  p = p * r + 1.0 / 6.0;
  p = p * r + 0.5;
  p = p * r + 1.0;
  p = p * r + 1.0;
  // In [2^52, 2^53) the spacing of doubles is 1, so shifted's bits are kRound's plus n.
  std::int64_t shifted_bits = 0, round_bits = 0;
  std::memcpy(&shifted_bits, &shifted, sizeof shifted);
  std::memcpy(&round_bits, &kRound, sizeof kRound);
  const std::int64_t scale_bits = (shifted_bits - round_bits + 1023) << 52;  // 2^n
  double scale = 0.0;
  std::memcpy(&scale, &scale_bits, sizeof scale);
  return p * scale;
}

}  // namespace astrodeck::detail
