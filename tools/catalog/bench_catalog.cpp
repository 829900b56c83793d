// Catalog costs paid at service start-up: loading data/hipparcos_nav_v75.csv, choosing the
// navigation stars, and HIP look-ups. Run from the repository root (or pass
// ASTRODECK_CATALOG=path in the environment).
#include <benchmark/benchmark.h>

#include <cstdlib>
#include <string>

#include "astrodeck/core/catalog.hpp"
#include "astrodeck/io/catalog_file.hpp"

namespace astrodeck {
namespace {

std::string CatalogPath() {
  const char* env = std::getenv("ASTRODECK_CATALOG");
  return env != nullptr ? env : "data/hipparcos_nav_v75.csv";
}

void BM_LoadCatalog(benchmark::State& state) {
  const std::string path = CatalogPath();
  std::size_t stars = 0;
  for (auto _ : state) {
    const auto loaded = io::LoadCatalog(path);
    if (!loaded.ok()) {
      state.SkipWithError(loaded.ErrorText().c_str());
      return;
    }
    stars = loaded.value.size();
    benchmark::DoNotOptimize(stars);
  }
  state.counters["stars"] = static_cast<double>(stars);
}
BENCHMARK(BM_LoadCatalog)->Unit(benchmark::kMillisecond);

void BM_SelectNavigationStars(benchmark::State& state) {
  const auto loaded = io::LoadCatalog(CatalogPath());
  if (!loaded.ok()) {
    state.SkipWithError(loaded.ErrorText().c_str());
    return;
  }
  const NavigationStarParams params = NavigationStarParamsFor(6.5, 0.013, 94.938);
  std::size_t kept = 0;
  for (auto _ : state) {
    const NavigationStarSelection selection = SelectNavigationStars(loaded.value, params);
    kept = selection.indices.size();
    benchmark::DoNotOptimize(kept);
  }
  state.counters["kept"] = static_cast<double>(kept);
}
BENCHMARK(BM_SelectNavigationStars)->Unit(benchmark::kMillisecond);

void BM_FindHip(benchmark::State& state) {
  const auto loaded = io::LoadCatalog(CatalogPath());
  if (!loaded.ok()) {
    state.SkipWithError(loaded.ErrorText().c_str());
    return;
  }
  std::uint32_t hip = 1;
  for (auto _ : state) {
    benchmark::DoNotOptimize(loaded.value.FindHip(hip));
    hip = hip >= 120000 ? 1 : hip + 7;
  }
}
BENCHMARK(BM_FindHip);

}  // namespace
}  // namespace astrodeck
