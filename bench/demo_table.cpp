// The demo's closing table (tools/demo.sh): the paper's numbers beside what the live system
// did, read from its recordings (`astrodeck record`) and calibration files, against the
// simulator's truth (the scenarios). A benchmark-side program: it compares with truth, which
// no estimator may read.
//
// Usage: astrodeck_demo_table DOCK_SCENARIO SEA_SCENARIO DOCK_CHECK.mcap SEA.mcap CAL_A1 CAL_A2
//   DOCK_CHECK.mcap: the dock night measured with the new calibrations (single-head and fused
//   ship attitudes against the dock reference: the paper's Table 3 check)
//   SEA.mcap: the at-sea run (single-head and fused against the true ship motion)
#include <cmath>
#include <cstdio>
#include <cstring>
#include <limits>
#include <map>
#include <string>
#include <vector>

#include "astrodeck/core/calibration.hpp"
#include "astrodeck/core/ship_motion.hpp"
#include "astrodeck/dds/cdr.hpp"
#include "astrodeck/dds/topics.hpp"
#include "astrodeck/io/calibration_file.hpp"
#include "astrodeck/mcap/mcap.hpp"
#include "scenario_run.hpp"

namespace astrodeck {
namespace {

std::vector<msg::ShipAttitude> ShipAttitudes(const std::string& path) {
  std::vector<msg::ShipAttitude> out;
  std::string error;
  std::unique_ptr<mcap::Reader> reader = mcap::Reader::Open(path, &error);
  if (reader == nullptr) {
    std::fprintf(stderr, "%s\n", error.c_str());
    std::exit(1);
  }
  reader->ReadAll(
      [&](const mcap::Channel& channel, const mcap::Message& message) {
        if (channel.topic != dds::topics::kShipAttitude.name) return true;
        msg::ShipAttitude m;
        if (dds::FromCdr(message.data, &m)) out.push_back(m);
        return true;
      },
      &error);
  return out;
}

struct Rms {
  double sum2[3] = {0, 0, 0};
  int n = 0;
  std::vector<std::pair<double, std::int64_t>> worst;  // largest total error, epoch
  void Add(const msg::ShipAttitude& m, const ShipAttitudeAngles& truth) {
    const double d[3] = {std::remainder(m.heading_deg() - truth.heading_rad * kRadToDeg, 360.0),
                         m.pitch_deg() - truth.pitch_rad * kRadToDeg,
                         std::remainder(m.roll_deg() - truth.roll_rad * kRadToDeg, 360.0)};
    for (int a = 0; a < 3; ++a) sum2[a] += d[a] * 3600.0 * d[a] * 3600.0;
    ++n;
    if (std::getenv("ASTRODECK_DEMO_TABLE_DEBUG") != nullptr) {
      std::fprintf(stderr, "source %u at %lld: %.2f %.2f %.2f\n", m.source_id(), static_cast<long long>(m.utc_unix_ns()),
                   d[0] * 3600, d[1] * 3600, d[2] * 3600);
    }
  }
  double Of(int a) const { return n > 0 ? std::sqrt(sum2[a] / n) : std::numeric_limits<double>::quiet_NaN(); }
};

// Per source (A1, A2, fused), the RMS error of the valid ship attitudes against truth(t).
std::map<std::uint32_t, Rms> Errors(const std::vector<msg::ShipAttitude>& attitudes,
                                    const std::function<ShipAttitudeAngles(std::int64_t)>& truth) {
  std::map<std::uint32_t, Rms> errors;
  for (const msg::ShipAttitude& m : attitudes) {
    if (m.status() != msg::SOLUTION_OK && m.status() != msg::SOLUTION_DEGRADED) continue;
    // A fused epoch counts only when both heads were in it.
    if (m.source_id() == msg::SOURCE_ID_FUSED && m.heads_used_mask() != 3u) continue;
    errors[m.source_id()].Add(m, truth(m.utc_unix_ns()));
  }
  return errors;
}

void PrintRow(const char* label, const char* paper, const Rms& ours) {
  std::printf("  %-10s %-28s %7.2f %7.2f %7.2f   (%d epochs)\n", label, paper, ours.Of(0), ours.Of(1), ours.Of(2), ours.n);
}

struct HeadCalibration {
  InstallationCalibration calibration;
  AngleTripleArcsec error;  // against the simulated truth
};

// The same numbers as the text, as a markdown section (docs/results.md, tools/results.sh).
void WriteMarkdown(std::FILE* out, const std::string& title, const HeadCalibration heads[2],
                   std::map<std::uint32_t, Rms>& dock, std::map<std::uint32_t, Rms>& sea) {
  std::fprintf(out, "## %s\n\n", title.c_str());
  std::fprintf(out, "Table 2: installation angles and per-frame std, dock calibration by the sensor services.\n\n");
  std::fprintf(out, "| head | | azimuth | std | elevation | std | roll | std | error vs truth (dA cos E, dE, dg) | sigma | frames |\n");
  std::fprintf(out, "|---|---|---|---|---|---|---|---|---|---|---|\n");
  const char* paper[2] = {"| A1 | paper | 185.1093 deg | 9.18\" | 39.3734 deg | 5.89\" | -0.2262 deg | 63.55\" | | | 160 |",
                          "| A2 | paper | 274.9246 deg | 6.06\" | 35.1031 deg | 3.10\" | 0.0789 deg | 54.62\" | | | 120 |"};
  for (int s = 0; s < 2; ++s) {
    const InstallationCalibration& c = heads[s].calibration;
    const AngleTripleArcsec& e = heads[s].error;
    std::fprintf(out, "%s\n", paper[s]);
    std::fprintf(out, "| A%d | ours | %.4f deg | %.2f\" | %.4f deg | %.2f\" | %.4f deg | %.2f\" | %.3f\", %.3f\", %.3f\" | %.3f / %.3f / %.3f\" | %d |\n",
                 s + 1, c.angles.azimuth_rad * kRadToDeg, c.std_arcsec.azimuth, c.angles.elevation_rad * kRadToDeg,
                 c.std_arcsec.elevation, c.angles.roll_rad * kRadToDeg, c.std_arcsec.roll, e.azimuth, e.elevation, e.roll,
                 c.sigma_arcsec.azimuth * std::cos(c.angles.elevation_rad), c.sigma_arcsec.elevation, c.sigma_arcsec.roll,
                 c.frames_used);
  }
  auto rows = [&](const char* what, std::map<std::uint32_t, Rms>& errors) {
    std::fprintf(out, "\n%s, RMS (heading / pitch / roll):\n\n", what);
    std::fprintf(out, "| | paper | ours | epochs |\n|---|---|---|---|\n");
    const struct {
      const char* label;
      std::uint32_t source;
      const char* paper;
    } lines[] = {{"A1 alone", msg::SOURCE_ID_A1, "45.62 / 5.98 / 67.37\""},
                 {"A2 alone", msg::SOURCE_ID_A2, "50.38 / 74.12 / 4.42\""},
                 {"fused", msg::SOURCE_ID_FUSED, "under 10\" on every axis"}};
    for (const auto& line : lines) {
      const Rms& r = errors[line.source];
      std::fprintf(out, "| %s | %s | %.2f / %.2f / %.2f\" | %d |\n", line.label, line.paper, r.Of(0), r.Of(1), r.Of(2), r.n);
    }
  };
  rows("Table 3: the ship attitude checked in dock, against the dock reference", dock);
  rows("At sea (the ship rolling, A2 exposing 50 ms after A1), against the true ship attitude", sea);
  std::fprintf(out, "\n");
}

}  // namespace
}  // namespace astrodeck

int main(int argc, char** argv) {
  using namespace astrodeck;
  std::string markdown, title = "The paper's night";
  std::vector<std::string> args;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if ((a == "--markdown" || a == "--title") && i + 1 < argc) {
      (a == "--markdown" ? markdown : title) = argv[++i];
    } else {
      args.push_back(a);
    }
  }
  if (args.size() != 6) {
    std::fprintf(stderr,
                 "usage: astrodeck_demo_table DOCK_SCENARIO SEA_SCENARIO DOCK_CHECK.mcap SEA.mcap CAL_A1 CAL_A2 "
                 "[--markdown FILE (appended) --title TEXT]\n");
    return 2;
  }
  const ScenarioConfig dock = bench::LoadScenarioOrDie(args[0]);
  const ScenarioConfig sea = bench::LoadScenarioOrDie(args[1]);

  std::printf("\nThe paper (Guo et al. 2016) beside astrodeck, live over DDS on the simulated nights\n");
  std::printf("\nTable 2: installation angles (deg) and per-frame std (\"), dock calibration by the sensor services\n");
  std::printf("  %-10s %13s %7s %13s %7s %13s %7s   %s\n", "", "azimuth", "std", "elevation", "std", "roll", "std",
              "error against the simulated truth (dA cosE, dE, dg)");
  const char* paper_rows[2] = {"185.1093      9.18       39.3734   5.89       -0.2262   63.55",
                               "274.9246      6.06       35.1031   3.10        0.0789   54.62"};
  HeadCalibration heads[2];
  for (int s = 0; s < 2; ++s) {
    const io::Loaded<InstallationCalibration> cal = io::ReadCalibrationFile(args[4 + static_cast<std::size_t>(s)]);
    if (!cal.ok()) {
      std::fputs(cal.ErrorText().c_str(), stderr);
      return 1;
    }
    const InstallationCalibration& c = cal.value;
    const InstallationAngles truth = InstallationAnglesFromDeg(dock.sensors[static_cast<std::size_t>(s)].true_installation);
    const AngleTripleArcsec error = InstallationDifferenceArcsec(c.angles, truth);
    heads[s] = {c, error};
    std::printf("  A%d paper   %s\n", s + 1, paper_rows[s]);
    std::printf("  A%d ours    %13.4f %7.2f %13.4f %7.2f %13.4f %7.2f   %.3f\" %.3f\" %.3f\" (sigma %.3f / %.3f / %.3f\", %d frames)\n",
                s + 1, c.angles.azimuth_rad * kRadToDeg, c.std_arcsec.azimuth, c.angles.elevation_rad * kRadToDeg,
                c.std_arcsec.elevation, c.angles.roll_rad * kRadToDeg, c.std_arcsec.roll, error.azimuth, error.elevation,
                error.roll, c.sigma_arcsec.azimuth * std::cos(c.angles.elevation_rad), c.sigma_arcsec.elevation,
                c.sigma_arcsec.roll, c.frames_used);
  }

  const ShipAttitudeAngles reference = ShipAttitudeAnglesFromDeg(dock.attitude);
  std::map<std::uint32_t, Rms> dock_errors =
      Errors(ShipAttitudes(args[2]), [&](std::int64_t) { return reference; });
  std::printf("\nTable 3: the ship attitude checked in dock, RMS against the dock reference (\")\n");
  std::printf("  %-10s %-28s %7s %7s %7s\n", "", "paper (heading pitch roll)", "heading", "pitch", "roll");
  PrintRow("A1 alone", "45.62   5.98  67.37", dock_errors[msg::SOURCE_ID_A1]);
  PrintRow("A2 alone", "50.38  74.12   4.42", dock_errors[msg::SOURCE_ID_A2]);
  PrintRow("fused", "under 10 on every axis", dock_errors[msg::SOURCE_ID_FUSED]);

  const ShipMotion motion(sea.attitude, sea.track);
  const std::int64_t start_ns = UnixNsFromUtc(sea.start_utc);
  std::map<std::uint32_t, Rms> sea_errors = Errors(ShipAttitudes(args[3]), [&](std::int64_t utc_ns) {
    return motion.AttitudeAt(static_cast<double>(utc_ns - start_ns) * 1e-9);
  });
  std::printf("\nAt sea (the ship rolling, A2 exposing 50 ms after A1), RMS against the true ship attitude (\")\n");
  std::printf("  %-10s %-28s %7s %7s %7s\n", "", "paper (its single-head check)", "heading", "pitch", "roll");
  PrintRow("A1 alone", "45.62   5.98  67.37", sea_errors[msg::SOURCE_ID_A1]);
  PrintRow("A2 alone", "50.38  74.12   4.42", sea_errors[msg::SOURCE_ID_A2]);
  PrintRow("fused", "under 10 on every axis", sea_errors[msg::SOURCE_ID_FUSED]);
  const Rms& fused = sea_errors[msg::SOURCE_ID_FUSED];
  const bool under = fused.n > 0 && fused.Of(0) < 10.0 && fused.Of(1) < 10.0 && fused.Of(2) < 10.0;
  std::printf("\n  fused at sea: %s the paper's under-10\" claim on every axis\n", under ? "meets" : "DOES NOT MEET");
  if (!markdown.empty()) {
    std::FILE* out = std::fopen(markdown.c_str(), "a");
    if (out == nullptr) {
      std::fprintf(stderr, "cannot append to %s\n", markdown.c_str());
      return 1;
    }
    WriteMarkdown(out, title, heads, dock_errors, sea_errors);
    std::fprintf(out, "Fused at sea: %s the paper's under-10\" claim on every axis.\n\n", under ? "meets" : "does NOT meet");
    std::fclose(out);
  }
  return under ? 0 : 1;
}
