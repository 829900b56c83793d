// Core geometry costs: these sit on the per-star hot path of identification and attitude.
#include <benchmark/benchmark.h>

#include "astrodeck/core/camera.hpp"
#include "astrodeck/core/frames.hpp"

namespace astrodeck {
namespace {

void BM_PixelToSensor(benchmark::State& state) {
  CameraConfig config;
  if (state.range(0) != 0) config.distortion = {0.8, -3.0, 10.0, 2e-4, -3e-4};
  const PinholeCamera camera(config);
  double col = 10.0;
  for (auto _ : state) {
    benchmark::DoNotOptimize(camera.PixelToSensor({col, 700.0}));
    col = col > 1000.0 ? 10.0 : col + 1.0;
  }
}
BENCHMARK(BM_PixelToSensor)->Arg(0)->Arg(1)->ArgName("distorted");

void BM_SensorToPixel(benchmark::State& state) {
  const PinholeCamera camera{CameraConfig{}};
  const Vec3 w = Vec3(1.0, 0.02, -0.03).normalized();
  for (auto _ : state) benchmark::DoNotOptimize(camera.SensorToPixel(w));
}
BENCHMARK(BM_SensorToPixel);

void BM_EulerRoundTrip(benchmark::State& state) {
  double a = 0.1;
  for (auto _ : state) {
    const Mat3 R = DeckFromSensor({a, 0.6, -0.004});
    benchmark::DoNotOptimize(InstallationFromMatrix(R));
    a += 1e-3;
  }
}
BENCHMARK(BM_EulerRoundTrip);

}  // namespace
}  // namespace astrodeck
