// astrodeck earth-orientation: check an IERS finals2000A file, show its values at an instant,
// or serve it on DDS (topic astrodeck/earth_orientation) so that one host's file serves every
// sensor service (docs/deployment.md#earth-orientation).
#include <chrono>
#include <cstdio>
#include <thread>

#include "astrodeck/app/program.hpp"
#include "astrodeck/core/format.hpp"
#include "astrodeck/core/time.hpp"
#include "astrodeck/dds/convert.hpp"
#include "astrodeck/dds/participant.hpp"
#include "astrodeck/dds/topics.hpp"
#include "astrodeck/dds/writer.hpp"
#include "astrodeck/io/earth_orientation_file.hpp"
#include "commands.hpp"

namespace astrodeck::cli {
namespace {

const std::vector<OptionSpec> kOptions = {
    {"at", "UTC", "print the interpolated values at this instant (ISO 8601, e.g. 2013-03-15T13:00:00Z)"},
    {"warn-after-days", "D", "with --at: the prediction age that warns (0..366), default 30"},
    {"degrade-after-days", "D", "with --at: the prediction age that degrades (0..366), default 90"},
    {"publish", "", "serve the series on DDS until SIGINT/SIGTERM, again whenever the file is replaced"},
    {"source-id", "N", "with --publish: the sample's key (1..1000), default 1"},
    {"domain", "N", "DDS domain id (0..232), default 0"},
    {"dds-profile", "NAME", "participant profile, default astrodeck_participant"},
};

}  // namespace

int RunEarthOrientation(const std::vector<std::string>& argv) {
  const ParsedArgs args("earth-orientation", kOptions, argv);
  if (args.help()) {
    std::printf("usage: astrodeck earth-orientation FINALS2000A [--at UTC] [--publish [--source-id N] [--domain N]\n"
                "                                   [--dds-profile NAME]]\n\n"
                "Reads an IERS finals2000A file (observed values and Bulletin A predictions) and says\n"
                "what it holds; --at interpolates it; --publish serves it to every sensor service\n"
                "without a file of its own (topic astrodeck/earth_orientation, durable).\n\n%s",
                FormatOptions(kOptions).c_str());
    return 0;
  }
  if (args.positionals().size() != 1) throw UsageError("earth-orientation: give exactly one finals2000A file");
  const std::string path = args.positionals()[0];
  EarthOrientationAgeLimits limits;
  limits.warn_after_days = args.Number("warn-after-days", 0.0, 366.0, " days").value_or(limits.warn_after_days);
  limits.degrade_after_days = args.Number("degrade-after-days", 0.0, 366.0, " days").value_or(limits.degrade_after_days);
  if (const ConfigIssues issues = limits.Validate(); !issues.empty()) throw UsageError("earth-orientation: " + DescribeIssue(issues.front()));
  io::EarthOrientationSource source;
  std::string error;
  if (!source.Open(path, {}, limits, &error)) throw Failure(error);
  std::printf("%s\n", source.Summary().c_str());
  if (const auto at = args.Value("at")) {
    const UtcParseResult utc = ParseIso8601Utc(*at);
    if (utc.status == TimeStatus::kInvalid) throw UsageError("earth-orientation: --at '" + *at + "': " + utc.error);
    const EarthOrientationLookup lookup = source.At(UnixNsFromUtc(utc.utc));
    std::printf("%s: UT1-UTC %s s, xp %s\", yp %s\" (%s%s%s)\n", FormatIso8601Utc(utc.utc, 3).c_str(),
                FormatFixed(lookup.values.dut1_s, 7).c_str(), FormatFixed(lookup.values.xp_arcsec, 6).c_str(),
                FormatFixed(lookup.values.yp_arcsec, 6).c_str(), EarthOrientationQualityName(lookup.quality),
                lookup.reason.empty() ? "" : "; ", lookup.reason.c_str());
    if (!lookup.usable()) return 1;
  }
  if (!args.Flag("publish")) return 0;

  dds::ParticipantOptions options;
  options.domain_id = static_cast<std::uint32_t>(args.Integer("domain", 0, 232).value_or(0));
  options.profile = args.Value("dds-profile").value_or(dds::kParticipantProfile);
  options.name = "astrodeck-earth-orientation";
  const auto source_id = static_cast<std::uint32_t>(args.Integer("source-id", 1, 1000).value_or(1));
  const dds::Participant participant(options);
  dds::Writer<msg::EarthOrientationSeries> writer(participant, dds::topics::kEarthOrientation);
  const std::atomic<bool>& stop = app::StopOnSignals();
  auto publish = [&] {
    const EarthOrientationSeries& series = source.series();
    if (!writer.Write(dds::EarthOrientationSeriesMsg(source_id, dds::NowUtcUnixNs(), series))) {
      std::fprintf(stderr, "astrodeck earth-orientation: warning: the series was not written\n");
    }
    std::printf("serving %zu days on domain %u (topic %s; SIGINT or SIGTERM to stop)\n",
                std::min(series.size(), dds::kMaxEarthOrientationDays), options.domain_id, dds::topics::kEarthOrientation.name);
    std::fflush(stdout);
  };
  publish();
  while (!stop.load()) {
    std::this_thread::sleep_for(std::chrono::milliseconds(500));
    const io::EarthOrientationSource::Reload reload = source.ReloadIfChanged();
    if (!reload.changed) continue;
    std::fprintf(stderr, "astrodeck earth-orientation: %s\n", reload.message.c_str());
    if (reload.ok) publish();
  }
  return 0;
}

}  // namespace astrodeck::cli
