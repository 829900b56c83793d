// Star extraction cost per frame: a realistic 1024 x 1024 16-bit frame (30 stars of mixed
// magnitudes, a few smeared by ship rotation, full noise model, 20 hot pixels, a few cosmic
// rays), rendered once outside the timing loop. Target: well under 20 ms on one core, so
// OpenCV's own threads (sepFilter2D, connectedComponents) are switched off except in the
// *Threaded variant. Run with --benchmark_repetitions=10 for the median.
#include <benchmark/benchmark.h>

#include <opencv2/core.hpp>
#include <random>

#include "astrodeck/core/extraction.hpp"
#include "astrodeck/core/render.hpp"
#include "bench_frames.hpp"

namespace astrodeck {
namespace {

cv::Mat RealisticFrame(const ImagingConfig& imaging) {
  std::mt19937_64 rng(1);
  return RenderFrame(bench::ThirtyStarFrame(imaging, false, 5), imaging, rng).image;
}

// OpenCV's thread count for one benchmark (0 = no threads), restored afterwards.
class OpenCvThreads {
 public:
  explicit OpenCvThreads(int n) : saved_(cv::getNumThreads()) { cv::setNumThreads(n); }
  ~OpenCvThreads() { cv::setNumThreads(saved_); }
  OpenCvThreads(const OpenCvThreads&) = delete;
  OpenCvThreads& operator=(const OpenCvThreads&) = delete;

 private:
  int saved_;
};

ExtractionConfig BenchConfig(const ImagingConfig& imaging) {
  ExtractionConfig config;
  config.gain_e_per_adu = imaging.gain_e_per_adu;
  config.saturation_adu = imaging.bias_adu + 0.99 * imaging.full_well_e / imaging.gain_e_per_adu;
  return config;
}

void RunExtraction(benchmark::State& state, bool gaussian_fit, bool with_map, int threads = 0) {
  const OpenCvThreads scoped(threads);
  const ImagingConfig imaging;
  const cv::Mat image = RealisticFrame(imaging);
  ExtractionConfig config = BenchConfig(imaging);
  config.gaussian_fit = gaussian_fit;
  const std::vector<cv::Point> hot =
      with_map ? HotPixelPositions(imaging, image.cols, image.rows) : std::vector<cv::Point>{};
  StarExtractor extractor(config);
  std::size_t stars = 0;
  for (auto _ : state) {
    ExtractionResult result = extractor.Extract(image, hot);
    stars = result.stars.size();
    benchmark::DoNotOptimize(result.stars.data());
  }
  state.counters["stars"] = static_cast<double>(stars);
}

void BM_Extract1024(benchmark::State& state) {
  RunExtraction(state, false, false);
}
BENCHMARK(BM_Extract1024)->Unit(benchmark::kMillisecond);

void BM_Extract1024WithHotPixelMap(benchmark::State& state) {
  RunExtraction(state, false, true);
}
BENCHMARK(BM_Extract1024WithHotPixelMap)->Unit(benchmark::kMillisecond);

void BM_Extract1024GaussianFit(benchmark::State& state) {
  RunExtraction(state, true, true);
}
BENCHMARK(BM_Extract1024GaussianFit)->Unit(benchmark::kMillisecond);

// OpenCV free to use its default threads (this machine: 2 cores).
void BM_Extract1024Threaded(benchmark::State& state) {
  RunExtraction(state, false, false, -1);
}
BENCHMARK(BM_Extract1024Threaded)->Unit(benchmark::kMillisecond)->UseRealTime();

// A fresh extractor each frame: includes allocating the work images.
void BM_ExtractStarsOneShot1024(benchmark::State& state) {
  const OpenCvThreads scoped(0);
  const ImagingConfig imaging;
  const cv::Mat image = RealisticFrame(imaging);
  const ExtractionConfig config = BenchConfig(imaging);
  for (auto _ : state) {
    ExtractionResult result = ExtractStars(image, config);
    benchmark::DoNotOptimize(result.stars.data());
  }
}
BENCHMARK(BM_ExtractStarsOneShot1024)->Unit(benchmark::kMillisecond);

// Tracking mode: the same frame searched only in windows around its stars (truth pixels
// here, the predictions in the pipeline), `half` px half-size; trail_px > 0 smears every
// star (the at-sea case, where the streak fits dominate).
void RunExtractWindows(benchmark::State& state, int half, double trail_px) {
  const OpenCvThreads scoped(0);
  const ImagingConfig imaging;
  const RenderInput input = bench::ThirtyStarFrame(imaging, false, 5, trail_px);
  std::mt19937_64 rng(1);
  const cv::Mat image = RenderFrame(input, imaging, rng).image;
  std::vector<cv::Rect> windows;
  for (const StarTrack& star : input.stars) {
    const int col = static_cast<int>(0.5 * (star.start.col_px + star.end.col_px));
    const int row = static_cast<int>(0.5 * (star.start.row_px + star.end.row_px));
    windows.emplace_back(col - half, row - half, 2 * half + 1, 2 * half + 1);
  }
  StarExtractor extractor(BenchConfig(imaging));
  std::size_t stars = 0;
  for (auto _ : state) {
    ExtractionResult result = extractor.ExtractWindows(image, windows);
    stars = result.stars.size();
    benchmark::DoNotOptimize(result.stars.data());
  }
  state.counters["stars"] = static_cast<double>(stars);
  state.counters["windows"] = static_cast<double>(windows.size());
}

void BM_ExtractWindows1024(benchmark::State& state) {
  RunExtractWindows(state, static_cast<int>(state.range(0)), 0.0);
}
BENCHMARK(BM_ExtractWindows1024)->Arg(12)->Arg(19)->Arg(32)->Unit(benchmark::kMillisecond);

// At sea: every star trailed by state.range(0) px, windows of half-size 8 + 0.75 trail + 3
// (the pipeline's rule with its default 8 px margin).
void BM_ExtractWindowsTrailed1024(benchmark::State& state) {
  const double trail = static_cast<double>(state.range(0));
  RunExtractWindows(state, static_cast<int>(8.0 + 0.75 * trail + 3.0), trail);
}
BENCHMARK(BM_ExtractWindowsTrailed1024)->Arg(6)->Arg(12)->Arg(18)->Unit(benchmark::kMillisecond);

// A whole trailed frame (lost-in-space at sea).
void BM_ExtractTrailed1024(benchmark::State& state) {
  const OpenCvThreads scoped(0);
  const ImagingConfig imaging;
  std::mt19937_64 rng(1);
  const cv::Mat image =
      RenderFrame(bench::ThirtyStarFrame(imaging, false, 5, static_cast<double>(state.range(0))),
                  imaging, rng)
          .image;
  StarExtractor extractor(BenchConfig(imaging));
  std::size_t stars = 0;
  for (auto _ : state) {
    ExtractionResult result = extractor.Extract(image, {});
    stars = result.stars.size();
    benchmark::DoNotOptimize(result.stars.data());
  }
  state.counters["stars"] = static_cast<double>(stars);
}
BENCHMARK(BM_ExtractTrailed1024)->Arg(12)->Unit(benchmark::kMillisecond);

}  // namespace
}  // namespace astrodeck
