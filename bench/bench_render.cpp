// Image formation cost per frame: a 1024 x 1024 16-bit frame with 30 stars of mixed
// magnitudes (a few smeared by a few pixels of ship rotation) and the full noise model.
// Target: under 50 ms on one core.
#include <benchmark/benchmark.h>

#include <cmath>
#include <random>

#include "astrodeck/core/render.hpp"
#include "bench_frames.hpp"

namespace astrodeck {
namespace {

using bench::ThirtyStarFrame;

void BM_RenderFrame1024Noisy(benchmark::State& state) {
  const ImagingConfig config;
  const RenderInput input = ThirtyStarFrame(config, false, 0);
  std::mt19937_64 rng(1);
  for (auto _ : state) {
    RenderedFrame frame = RenderFrame(input, config, rng);
    benchmark::DoNotOptimize(frame.image.data);
  }
}
BENCHMARK(BM_RenderFrame1024Noisy)->Unit(benchmark::kMillisecond);

void BM_RenderFrame1024NoisyWithStreakAndCosmicRays(benchmark::State& state) {
  const ImagingConfig config;
  const RenderInput input = ThirtyStarFrame(config, true, 5);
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
  const RenderInput input = ThirtyStarFrame(config, false, 0);
  std::mt19937_64 rng(1);
  for (auto _ : state) {
    RenderedFrame frame = RenderFrame(input, config, rng);
    benchmark::DoNotOptimize(frame.image.data);
  }
}
BENCHMARK(BM_RenderFrame1024Noiseless)->Unit(benchmark::kMillisecond);

}  // namespace
}  // namespace astrodeck
