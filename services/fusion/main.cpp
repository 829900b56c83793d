// astrodeck-fusion --config config/fusion.yaml: the ship attitude fused from all heads, live.
// Exit codes (app/program.hpp): 0 after SIGINT/SIGTERM, 1 failure at start (message on
// stderr), 2 usage error.
#include <cstdio>
#include <string>
#include <vector>

#include "astrodeck/app/args.hpp"
#include "astrodeck/app/head_values.hpp"
#include "astrodeck/app/program.hpp"
#include "astrodeck/io/config_loader.hpp"
#include "fusion_service.hpp"

namespace {

using astrodeck::app::OptionSpec;

const std::vector<OptionSpec> kOptions = {
    {"config", "FILE", "the fusion file (heads, skew, consistency, radar mounts); required"},
    {"calibration", "HEAD=FILE", "a head's calibration file, used until one arrives on DDS; once per head", true},
    {"service-id", "N", "ServiceStatus.service_id (1..4294967295), default 200"},
    {"domain", "N", "DDS domain id (0..232), default 0"},
    {"dds-profile", "NAME", "participant profile, default astrodeck_participant"},
};

constexpr const char* kProgram = "astrodeck-fusion";

int Run(const std::vector<std::string>& argv) {
  using namespace astrodeck;
  const app::ParsedArgs args(kProgram, kOptions, argv, "astrodeck-fusion --help");
  if (args.help()) {
    std::printf(
        "usage: astrodeck-fusion --config FUSION.yaml [--calibration A1=FILE ...] [options]\n\n"
        "The ship attitude from all heads, live: each head's star observations, the installation\n"
        "calibrations (durable topic; files as a fallback) and an optional angular rate in; the fused\n"
        "ShipAttitude (SOURCE_ID_FUSED), a RadarMountAttitude per mount, a HeadAlignment per pair of\n"
        "heads and a status heartbeat out. See docs/fusion.md and docs/services.md.\n\noptions:\n%s",
        app::FormatOptions(kOptions).c_str());
    return app::kExitOk;
  }
  if (!args.positionals().empty()) throw app::UsageError(std::string(kProgram) + ": unexpected argument " + args.positionals()[0]);
  fusion::ServiceOptions options;
  options.fusion_file = args.Required("config");
  // The heads named in --calibration must be the fusion file's: read it once here for that.
  const io::Loaded<FusionConfig> config = io::LoadFusionConfig(options.fusion_file);
  if (!config.ok()) throw app::Failure(config.ErrorText());
  options.calibration_files = app::HeadValues(args, "calibration", config.value.HeadIds(), kProgram);
  options.service_id = static_cast<std::uint32_t>(args.Integer("service-id", 1, 4294967295LL).value_or(200));
  options.participant.domain_id = static_cast<std::uint32_t>(args.Integer("domain", 0, 232).value_or(0));
  if (const auto profile = args.Value("dds-profile")) options.participant.profile = *profile;
  options.participant.name = kProgram;

  const std::atomic<bool>& stop = app::StopOnSignals();
  fusion::FusionService service(options);
  service.Run(stop);
  return app::kExitOk;
}

}  // namespace

int main(int argc, char** argv) {
  const std::vector<std::string> argv_list(argv + 1, argv + argc);
  return astrodeck::app::RunGuarded(kProgram, "", [&] { return Run(argv_list); });
}
