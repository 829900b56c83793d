// Speed and scaling (issue 17 part 4, docs/results.md): one core, medians over frames.
//
//   1. Per stage on the bundled A1 (1024 x 1024, the paper's dock night, the real catalog):
//      extraction of a whole frame (and per megapixel), lost-in-space identification,
//      tracking (the whole windowed frame), the attitude solve (QUEST with its outlier test),
//      the apparent place per star, and fusion per epoch.
//   2. Stars per frame, 10 to 200: a synthetic catalog around the boresight with the density
//      that puts that many stars in the field (V 2-6.5, the magnitudes of a real sky), the
//      same night and camera.
//   3. Image size: 1024 and 2048 square (the same optics and field; half the pixel pitch).
//   4. Heads: the fusion engine per epoch for 1 to 4 heads of 60 stars.
// Peak memory per service comes from the real processes: astrodeck_bench_e2e_latency.
//
// Usage: astrodeck_bench_scaling [--frames N=40] [--markdown FILE (appended)]
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdarg>
#include <cstdio>
#include <cstdlib>
#include <random>
#include <string>
#include <utility>
#include <vector>

#include <opencv2/core/utility.hpp>

#include "astrodeck/core/apparent_place.hpp"
#include "astrodeck/io/catalog_file.hpp"
#include "fusion_run.hpp"

namespace astrodeck {
namespace {

double Median(std::vector<double> v) {
  if (v.empty()) return 0.0;
  std::sort(v.begin(), v.end());
  return v[v.size() / 2];
}

struct StageTimes {
  std::vector<double> extract_ms, identify_ms, attitude_ms, frame_ms, stars;
  int frames = 0, ok = 0;
};

// Every frame through a pipeline; `tracking` false: each frame lost-in-space. With tracking,
// the first frame (lost-in-space, no prior yet) is left out of the times.
StageTimes Run(const ScenarioConfig& scenario, const io::SensorSetup& setup, const StarCatalog& catalog, int frames,
               bool tracking) {
  StageTimes t;
  bench::RunSensorFramesWith(
      scenario, 0, setup, catalog, frames,
      [&](const SimulatedFrame& truth, const FrameSolution& solution) {
        ++t.frames;
        if (tracking && truth.index == 0) return;
        if (!solution.ok()) return;
        ++t.ok;
        t.extract_ms.push_back(solution.extraction_ms);
        t.identify_ms.push_back(solution.identification_ms);
        t.attitude_ms.push_back(solution.attitude_ms);
        t.frame_ms.push_back(solution.extraction_ms + solution.identification_ms + solution.attitude_ms);
        t.stars.push_back(solution.used);
      },
      tracking);
  return t;
}

// A synthetic sky: stars uniform within `radius` of `centre` (ICRS unit vector), with the
// density that puts `per_field` of them in a field of `field_area_sr`, V in [2, 6.5] with the
// real sky's counts (N(<V) ~ 10^(0.47 V)). No proper motion or parallax.
StarCatalog SyntheticSky(const Vec3& centre, double radius_rad, int per_field, double field_area_sr, std::uint64_t seed) {
  const double cap_sr = 2.0 * kPi * (1.0 - std::cos(radius_rad));
  const int n = static_cast<int>(std::lround(per_field * cap_sr / field_area_sr));
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  const Vec3 east = Vec3::UnitZ().cross(centre).normalized(), north = centre.cross(east);
  std::vector<CatalogStar> stars;
  const double v_min = 2.0, v_max = 6.5, slope = 0.47 * std::log(10.0);
  for (int i = 0; i < n; ++i) {
    // Uniform on the cap: cos(angle) uniform in [cos radius, 1].
    const double c = 1.0 - u(rng) * (1.0 - std::cos(radius_rad));
    const double s = std::sqrt(1.0 - c * c), phi = 2.0 * kPi * u(rng);
    const Vec3 v = c * centre + s * (std::cos(phi) * east + std::sin(phi) * north);
    CatalogStar star;
    star.hip = static_cast<std::uint32_t>(i + 1);
    star.ra_rad = WrapTwoPi(std::atan2(v.y(), v.x()));
    star.dec_rad = std::asin(std::clamp(v.z(), -1.0, 1.0));
    // Inverse of the truncated exponential law.
    const double x = u(rng);
    star.v_mag = v_min + std::log(1.0 + x * (std::exp(slope * (v_max - v_min)) - 1.0)) / slope;
    star.b_v = 0.6;
    stars.push_back(star);
  }
  return StarCatalog(std::move(stars));
}

// The same frames lost-in-space and tracking; says on stderr how many solved.
std::pair<StageTimes, StageTimes> RunBoth(const ScenarioConfig& scenario, const io::SensorSetup& setup,
                                          const StarCatalog& catalog, int frames, const std::string& label) {
  std::pair<StageTimes, StageTimes> both{Run(scenario, setup, catalog, frames, false), Run(scenario, setup, catalog, frames, true)};
  std::fprintf(stderr, "  %s: %d of %d frames solved lost-in-space, %d of %d tracking\n", label.c_str(), both.first.ok,
               both.first.frames, both.second.ok, both.second.frames - 1);
  return both;
}

struct Table {
  std::string text;
  void Blank() { text += "\n"; }
  void Line(const char* format, ...) __attribute__((format(printf, 2, 3))) {
    char buffer[1024];
    va_list args;
    va_start(args, format);
    std::vsnprintf(buffer, sizeof buffer, format, args);
    va_end(args);
    text += buffer;
    text += "\n";
  }
};

}  // namespace
}  // namespace astrodeck

int main(int argc, char** argv) {
  using namespace astrodeck;
  int frames = 40;
  std::string markdown;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "--help" || a == "-h") {
      std::printf("usage: astrodeck_bench_scaling [--frames N=40 (5-1000)] [--markdown FILE (appended)]\n"
                  "  per-stage times, stars per frame 10-200, image sizes 1024 and 2048, fusion for 1-4 heads;\n"
                  "  one core, medians over the frames\n");
      return 0;
    }
    if (a == "--frames" && i + 1 < argc) {
      frames = std::atoi(argv[++i]);
      if (frames < 5 || frames > 1000) {
        std::fprintf(stderr, "--frames: '%s' is not an integer in [5, 1000]\n", argv[i]);
        return 2;
      }
    } else if (a == "--markdown" && i + 1 < argc) {
      markdown = argv[++i];
    } else {
      std::fprintf(stderr, "unknown argument %s (see --help)\n", a.c_str());
      return 2;
    }
  }
  cv::setNumThreads(0);  // one core, as the services run
  const io::Loaded<StarCatalog> catalog = io::LoadCatalog(std::string(ASTRODECK_SOURCE_DIR) + "/data/hipparcos_nav_v75.csv");
  if (!catalog.ok()) {
    std::fputs(catalog.ErrorText().c_str(), stderr);
    return 1;
  }
  ScenarioConfig dock = bench::LoadScenarioOrDie(std::string(ASTRODECK_SOURCE_DIR) + "/config/scenarios/paper-dock.yaml");
  dock.sensors.resize(1);  // A1
  dock.sensors[0].frames = frames;
  const io::SensorSetup a1 = bench::LoadBundledSensorSetupOrDie(SensorId::kA1);
  Table md;

  // 1. Per stage.
  std::fprintf(stderr, "per stage ...\n");
  const StageTimes lis = Run(dock, a1, catalog.value, frames, false);
  const StageTimes track = Run(dock, a1, catalog.value, frames, true);
  const double megapixels = a1.sensor.camera.width_px * a1.sensor.camera.height_px / 1e6;
  // The apparent place: one sky frame, then every catalog star through the chain.
  const Refraction refraction({RefractionModel::kErfa, dock.weather.pressure_hpa, dock.weather.temperature_c,
                               dock.weather.relative_humidity, 0.65});
  std::vector<double> sky_us, per_star_us;
  for (int r = 0; r < 5; ++r) {
    const auto t0 = std::chrono::steady_clock::now();
    const SkyFrame sky = PrepareSkyFrame({dock.start_utc, dock.track.start, dock.earth_orientation});
    const auto t1 = std::chrono::steady_clock::now();
    int ok = 0;
    for (const CatalogStar& star : catalog.value) ok += sky.Observe(star, refraction).status == ObservedPlaceStatus::kOk;
    const auto t2 = std::chrono::steady_clock::now();
    sky_us.push_back(std::chrono::duration<double, std::micro>(t1 - t0).count());
    per_star_us.push_back(std::chrono::duration<double, std::micro>(t2 - t1).count() / static_cast<double>(catalog.value.size()));
    if (ok == 0) std::fprintf(stderr, "no star observed\n");
  }
  const double fusion_us = bench::SyntheticFusionMicroseconds(2, 60);
  md.Line("### Per stage (bundled A1, 1024 x 1024, the paper's dock night, %d frames, one core, medians)", frames);
  md.Blank();
  md.Line("| stage | time | note |");
  md.Line("|---|---|---|");
  md.Line("| extraction, whole frame | %.2f ms (%.2f ms per megapixel) | lost-in-space frames: the whole image searched |",
          Median(lis.extract_ms), Median(lis.extract_ms) / megapixels);
  md.Line("| lost-in-space identification | %.3f ms | %.0f stars used |", Median(lis.identify_ms), Median(lis.stars));
  md.Line("| attitude (QUEST, outlier test, covariance) | %.3f ms | |", Median(lis.attitude_ms));
  md.Line("| whole frame, lost-in-space | %.2f ms | |", Median(lis.frame_ms));
  md.Line("| tracking: extraction in windows | %.2f ms | |", Median(track.extract_ms));
  md.Line("| tracking identification | %.3f ms | |", Median(track.identify_ms));
  md.Line("| whole frame, tracking | %.2f ms | |", Median(track.frame_ms));
  md.Line("| apparent place, per star | %.2f us | and %.0f us per frame for the sky frame (ERFA's eraApco13) |",
          Median(per_star_us), Median(sky_us));
  md.Line("| fusion, 2 heads x 60 stars | %.1f us per epoch | synthetic |", fusion_us);
  md.Blank();

  // 2. Stars per frame.
  std::fprintf(stderr, "stars per frame ...\n");
  // The boresight's sky direction: the catalog star nearest the image centre in frame 0.
  const SensorSimulator probe(dock, 0, catalog.value);
  const SimulatedFrame first = probe.Frame(0);
  const PinholeCamera camera(a1.sensor.camera);
  std::uint32_t centre_hip = 0;
  double best = 1e300;
  for (const TruthStar& star : first.stars) {
    const double d = std::hypot(star.pixel.col_px - a1.sensor.camera.principal_point_col_px,
                                star.pixel.row_px - a1.sensor.camera.principal_point_row_px);
    if (d < best) {
      best = d;
      centre_hip = star.hip;
    }
  }
  const Vec3 centre = catalog.value.FindHip(centre_hip)->UnitVectorIcrs();
  const double field_sr = camera.FieldOfViewWidthRad() * camera.FieldOfViewHeightRad();
  md.Line("### Stars per frame (a synthetic sky of that density, the same night and camera)");
  md.Blank();
  md.Line("| stars in the field | used (median) | extraction | lost-in-space id | attitude | whole frame, lost-in-space | whole frame, tracking |");
  md.Line("|---|---|---|---|---|---|---|");
  for (int per_field : {10, 25, 50, 100, 200}) {
    const StarCatalog sky = SyntheticSky(centre, 15.0 * kDegToRad, per_field, field_sr, 17 + per_field);
    ScenarioConfig synthetic = dock;
    synthetic.magnitude_limit = 6.5;
    const auto [l, t] = RunBoth(synthetic, a1, sky, frames, std::to_string(per_field) + " stars");
    md.Line("| %d | %.0f | %.2f ms | %.3f ms | %.3f ms | %.2f ms | %.2f ms |", per_field, Median(l.stars), Median(l.extract_ms),
            Median(l.identify_ms), Median(l.attitude_ms), Median(l.frame_ms), Median(t.frame_ms));
  }
  md.Blank();

  // 3. Image size.
  std::fprintf(stderr, "image size ...\n");
  md.Line("### Image size (the same optics and 8 deg field, the real catalog)");
  md.Blank();
  md.Line("| image | extraction, whole frame | per megapixel | whole frame, lost-in-space | whole frame, tracking |");
  md.Line("|---|---|---|---|---|");
  for (int size : {1024, 2048}) {
    io::SensorSetup setup = a1;
    CameraConfig& c = setup.sensor.camera;
    const double scale = static_cast<double>(size) / c.width_px;
    c.width_px = c.height_px = size;
    c.pixel_pitch_mm /= scale;
    c.principal_point_col_px = (c.principal_point_col_px + 0.5) * scale - 0.5;
    c.principal_point_row_px = (c.principal_point_row_px + 0.5) * scale - 0.5;
    setup.sensor.blend_separation_px *= scale;
    ScenarioConfig scenario = dock;
    scenario.sensors[0].sensor.camera = c;
    scenario.imaging.psf_sigma_px *= scale;  // the same optics: the spot twice as many pixels wide
    setup.pipeline.extraction.psf_sigma_px *= scale;
    const auto [l, t] = RunBoth(scenario, setup, catalog.value, frames, std::to_string(size) + " px");
    md.Line("| %d x %d | %.2f ms | %.2f ms | %.2f ms | %.2f ms |", size, size, Median(l.extract_ms),
            Median(l.extract_ms) / (size * size / 1e6), Median(l.frame_ms), Median(t.frame_ms));
  }
  md.Blank();

  // 4. Heads.
  std::fprintf(stderr, "heads ...\n");
  md.Line("### Heads (each its own sensor service; the fusion engine per epoch, 60 stars per head)");
  md.Blank();
  md.Line("| heads | fusion per epoch | sensor CPU at 10 Hz, tracking | at 50 Hz |");
  md.Line("|---|---|---|---|");
  const double frame_ms = Median(track.frame_ms);
  for (int heads = 1; heads <= 4; ++heads) {
    md.Line("| %d | %.1f us | %.1f %% of one core | %.1f %% |", heads, bench::SyntheticFusionMicroseconds(heads, 60),
            heads * frame_ms * 10.0 / 10.0, heads * frame_ms * 50.0 / 10.0);
  }
  md.Blank();
  std::fputs(md.text.c_str(), stdout);
  if (!markdown.empty()) {
    std::FILE* out = std::fopen(markdown.c_str(), "a");
    if (out == nullptr || std::fputs(md.text.c_str(), out) < 0 || std::fclose(out) != 0) {
      std::fprintf(stderr, "--markdown: cannot append to %s\n", markdown.c_str());
      return 1;
    }
  }
  return 0;
}
