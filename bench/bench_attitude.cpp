// Attitude from identified stars: QUEST against the q-method and SVD, and the whole
// EstimateAttitude step (geometry check, solve, residuals, rejection test, covariance).
// Pipeline budget: <= 1 ms per frame for identification plus attitude in tracking mode.
#include <benchmark/benchmark.h>

#include <random>
#include <vector>

#include "astrodeck/core/attitude.hpp"
#include "astrodeck/core/frames.hpp"

namespace astrodeck {
namespace {

// n noisy stars (3" per axis) in an 8 deg field, sensor A1's design pointing.
std::vector<AttitudeStar> MakeStars(int n) {
  std::mt19937_64 rng(42);
  const double half = std::tan(4.0 * kDegToRad);
  std::uniform_real_distribution<double> uniform(-half, half);
  std::normal_distribution<double> noise(0.0, 3.0 * kArcsecToRad);
  const Mat3 R_ref_from_sensor = DpFromSensor({185 * kDegToRad, 40 * kDegToRad, -0.2 * kDegToRad});
  std::vector<AttitudeStar> stars;
  for (int i = 0; i < n; ++i) {
    const Vec3 w = Vec3(1.0, uniform(rng), uniform(rng)).normalized();
    const Vec3 e1 = w.unitOrthogonal(), e2 = w.cross(e1);
    const Vec3 w_noisy = (w + noise(rng) * e1 + noise(rng) * e2).normalized();
    stars.push_back({static_cast<std::uint32_t>(i), w_noisy, R_ref_from_sensor * w, 3.0 * kArcsecToRad});
  }
  return stars;
}

void BM_SolveWahba(benchmark::State& state, WahbaMethod method) {
  const std::vector<AttitudeStar> stars = MakeStars(static_cast<int>(state.range(0)));
  for (auto _ : state) benchmark::DoNotOptimize(SolveWahba(stars, method));
}
BENCHMARK_CAPTURE(BM_SolveWahba, quest, WahbaMethod::kQuest)->Arg(10)->Arg(30)->ArgName("stars");
BENCHMARK_CAPTURE(BM_SolveWahba, q_method, WahbaMethod::kQMethod)->Arg(10)->Arg(30)->ArgName("stars");
BENCHMARK_CAPTURE(BM_SolveWahba, svd, WahbaMethod::kSvd)->Arg(10)->Arg(30)->ArgName("stars");

void BM_EstimateAttitude(benchmark::State& state, WahbaMethod method) {
  const AttitudeInput input{MakeStars(static_cast<int>(state.range(0)))};
  AttitudeConfig config;
  config.method = method;
  for (auto _ : state) benchmark::DoNotOptimize(EstimateAttitude(input, config));
}
BENCHMARK_CAPTURE(BM_EstimateAttitude, quest, WahbaMethod::kQuest)->Arg(10)->Arg(30)->ArgName("stars");
BENCHMARK_CAPTURE(BM_EstimateAttitude, q_method, WahbaMethod::kQMethod)->Arg(10)->Arg(30)->ArgName("stars");

// One false match 0.5 deg away: two solves.
void BM_EstimateAttitudeWithOutlier(benchmark::State& state) {
  AttitudeInput input{MakeStars(static_cast<int>(state.range(0)))};
  input.stars[3].v_ref = Eigen::AngleAxisd(0.5 * kDegToRad, input.stars[3].v_ref.unitOrthogonal()) *
                        input.stars[3].v_ref;
  for (auto _ : state) benchmark::DoNotOptimize(EstimateAttitude(input));
}
BENCHMARK(BM_EstimateAttitudeWithOutlier)->Arg(10)->Arg(30)->ArgName("stars");

}  // namespace
}  // namespace astrodeck
