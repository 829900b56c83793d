// One simulated frame of the paper's dock scenario with the real catalog: forward model
// (apparent place, refraction, projection of every candidate star) plus image formation.
// A live two-sensor run at 10 Hz has 50 ms per frame.
#include <benchmark/benchmark.h>

#include <cstdlib>

#include "astrodeck/core/simulator.hpp"
#include "astrodeck/io/catalog_file.hpp"
#include "astrodeck/io/config_loader.hpp"

namespace astrodeck {
namespace {

struct Fixture {
  ScenarioConfig scenario;
  StarCatalog catalog;
  Fixture() {
    const io::Loaded<ScenarioConfig> loaded = io::LoadScenarioConfig(ASTRODECK_SOURCE_DIR "/config/scenarios/paper-dock.yaml");
    const io::Loaded<StarCatalog> stars = io::LoadCatalog(ASTRODECK_SOURCE_DIR "/data/hipparcos_nav_v75.csv");
    if (!loaded.ok() || !stars.ok()) std::abort();
    scenario = loaded.value;
    catalog = stars.value;
  }
};

const Fixture& Shared() {
  static const Fixture fixture;
  return fixture;
}

void BM_ForwardModelOnly(benchmark::State& state) {
  const SensorSimulator simulator(Shared().scenario, 0, Shared().catalog);
  int k = 0;
  for (auto _ : state) benchmark::DoNotOptimize(simulator.Frame(k++ % 160));
  state.counters["candidates"] = static_cast<double>(simulator.candidate_count());
}
BENCHMARK(BM_ForwardModelOnly)->Unit(benchmark::kMillisecond);

void BM_ForwardModelAndRender(benchmark::State& state) {
  const SensorSimulator simulator(Shared().scenario, 0, Shared().catalog);
  int k = 0;
  double stars = 0;
  for (auto _ : state) {
    const SimulatedFrame frame = simulator.Frame(k % 160);
    std::mt19937_64 rng = simulator.ImageRng(k % 160);
    benchmark::DoNotOptimize(RenderFrame(frame.render, Shared().scenario.imaging, rng));
    stars += static_cast<double>(frame.stars.size());
    ++k;
  }
  state.counters["stars_per_frame"] = stars / k;
}
BENCHMARK(BM_ForwardModelAndRender)->Unit(benchmark::kMillisecond);

}  // namespace
}  // namespace astrodeck
