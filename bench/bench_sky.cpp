// Sky model cost per frame: one per-instant context (eraApco13) plus 50 stars through the
// apparent-place chain and per-star refraction. Target: under 1 ms on one core.
#include <benchmark/benchmark.h>

#include <vector>

#include "astrodeck/core/apparent_place.hpp"

namespace astrodeck {
namespace {

std::vector<CatalogStar> FiftyStars() {
  std::vector<CatalogStar> stars;
  for (int i = 0; i < 50; ++i) {
    CatalogStar star;
    star.hip = static_cast<std::uint32_t>(1000 + i);
    // A patch ~8 deg across around RA 100 deg, Dec +20 deg, up at the paper's dock.
    star.ra_rad = (96.0 + 0.16 * i) * kDegToRad;
    star.dec_rad = (16.0 + 0.16 * ((i * 7) % 50)) * kDegToRad;
    star.pm_ra_cosdec_mas_per_yr = 10.0 + i;
    star.pm_dec_mas_per_yr = -5.0 - i;
    star.parallax_mas = 5.0;
    stars.push_back(star);
  }
  return stars;
}

void BM_SkyFramePlus50Stars(benchmark::State& state) {
  const std::vector<CatalogStar> stars = FiftyStars();
  const Refraction refraction({RefractionModel::kErfa, 1021.7, 11.1, 0.5, 0.65});
  UtcTime utc{2013, 3, 15, 13, 0, 0.0};
  for (auto _ : state) {
    const SkyFrame frame = PrepareSkyFrame({utc, {31.9, 120.26, 5.0}, {0.2557, 0.0582, 0.3713}});
    for (const CatalogStar& star : stars) benchmark::DoNotOptimize(frame.Observe(star, refraction));
    utc.second += 0.1;
    if (utc.second >= 59.0) utc.second = 0.0;
  }
}
BENCHMARK(BM_SkyFramePlus50Stars)->Unit(benchmark::kMicrosecond);

void BM_SkyFrameOnly(benchmark::State& state) {
  const UtcTime utc{2013, 3, 15, 13, 0, 0.0};
  for (auto _ : state) {
    benchmark::DoNotOptimize(PrepareSkyFrame({utc, {31.9, 120.26, 5.0}, {}}));
  }
}
BENCHMARK(BM_SkyFrameOnly)->Unit(benchmark::kMicrosecond);

}  // namespace
}  // namespace astrodeck
