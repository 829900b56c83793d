// Image formation cost per frame: a 1024 x 1024 16-bit frame with 30 stars of mixed
// magnitudes (a few smeared by a few pixels of ship rotation) and the full noise model.
// Target: under 50 ms on one core.
#include <benchmark/benchmark.h>

#include <cmath>
#include <random>

#include "astrodeck/core/render.hpp"

namespace astrodeck {
namespace {

RenderInput ThirtyStarFrame(const ImagingConfig& config, bool with_false_objects) {
  RenderInput input;  // 1024 x 1024, 16 bit, 0.1 s
  std::mt19937_64 layout(17);
  std::uniform_real_distribution<double> position(20.0, 1000.0);
  std::uniform_real_distribution<double> magnitude(1.5, 7.5);
  for (int i = 0; i < 30; ++i) {
    const double col = position(layout);
    const double row = position(layout);
    const double electrons = StarElectrons(config, magnitude(layout), 1.2, input.exposure_s);
    // Every fifth star is smeared by ~3-5 px; the others move 0.3 px.
    const double smear = i % 5 == 0 ? 3.0 + 0.4 * (i / 5) : 0.3;
    input.stars.push_back({{col - 0.5 * smear, row - 0.2 * smear},
                           {col + 0.5 * smear, row + 0.2 * smear},
                           electrons});
  }
  if (with_false_objects) {
    input.false_objects.push_back(
        {FalseObject::Kind::kSatelliteStreak, {100.0, 900.0}, {700.0, 650.0}, 3.0e5});
    for (int i = 0; i < 5; ++i) {
      input.false_objects.push_back(
          {FalseObject::Kind::kCosmicRay, {position(layout), position(layout)}, {}, 8.0e3});
    }
  }
  return input;
}

void BM_RenderFrame1024Noisy(benchmark::State& state) {
  const ImagingConfig config;
  const RenderInput input = ThirtyStarFrame(config, false);
  std::mt19937_64 rng(1);
  for (auto _ : state) {
    RenderedFrame frame = RenderFrame(input, config, rng);
    benchmark::DoNotOptimize(frame.image.data);
  }
}
BENCHMARK(BM_RenderFrame1024Noisy)->Unit(benchmark::kMillisecond);

void BM_RenderFrame1024NoisyWithStreakAndCosmicRays(benchmark::State& state) {
  const ImagingConfig config;
  const RenderInput input = ThirtyStarFrame(config, true);
  std::mt19937_64 rng(1);
  for (auto _ : state) {
    RenderedFrame frame = RenderFrame(input, config, rng);
    benchmark::DoNotOptimize(frame.image.data);
  }
}
BENCHMARK(BM_RenderFrame1024NoisyWithStreakAndCosmicRays)->Unit(benchmark::kMillisecond);

void BM_RenderFrame1024Noiseless(benchmark::State& state) {
  ImagingConfig config;
  config.noise = false;
  const RenderInput input = ThirtyStarFrame(config, false);
  std::mt19937_64 rng(1);
  for (auto _ : state) {
    RenderedFrame frame = RenderFrame(input, config, rng);
    benchmark::DoNotOptimize(frame.image.data);
  }
}
BENCHMARK(BM_RenderFrame1024Noiseless)->Unit(benchmark::kMillisecond);

}  // namespace
}  // namespace astrodeck
