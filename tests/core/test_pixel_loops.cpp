// The vectorisable exp of the streak fit (pixel_loops.hpp) against the library's, over the
// whole range the fit uses and beyond.
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "pixel_loops.hpp"

namespace astrodeck::detail {
namespace {

TEST(ExpNonPositive, AgreesWithTheLibraryToTwoUlpDownTo700) {
  std::mt19937_64 rng(3);
  std::uniform_real_distribution<double> wide(-700.0, 0.0), near(-40.0, 0.0), tiny(-1e-3, 0.0);
  double worst = 0.0;
  for (int i = 0; i < 300000; ++i) {
    const double x = i % 3 == 0 ? wide(rng) : (i % 3 == 1 ? near(rng) : tiny(rng));
    const double expected = std::exp(x);
    const double relative = std::abs(ExpNonPositive(x) - expected) / expected;
    worst = std::max(worst, relative);
  }
  EXPECT_LT(worst, 4.5e-16);  // 2 ulp
  EXPECT_EQ(ExpNonPositive(0.0), 1.0);
  EXPECT_NEAR(ExpNonPositive(-1.0), std::exp(-1.0), 4.5e-16 * std::exp(-1.0));
  // Below -700 it holds at e^-700 (the fit's Gaussians are 0 there to any use).
  EXPECT_DOUBLE_EQ(ExpNonPositive(-1e6), std::exp(-700.0));
}

}  // namespace
}  // namespace astrodeck::detail
