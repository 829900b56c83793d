// astrodeck config check FILE...: loads each file with the loader its top-level keys call
// for, validates it and prints every error (file:line: key: problem).
#include <cstdio>

#include "astrodeck/io/config_loader.hpp"
#include "commands.hpp"

namespace astrodeck::cli {
namespace {

const char* const kUsage =
    "usage: astrodeck config check FILE...\n"
    "\n"
    "Checks sensor (config/sensors/*.yaml), site (config/site.yaml), fusion\n"
    "(config/fusion.yaml) and scenario (config/scenarios/*.yaml) files. Prints 'ok' per good file; errors go to stderr.\n"
    "Exit code 1 when any file has an error.\n";

template <typename T>
bool Report(const io::Loaded<T>& loaded, const std::string& path, const char* kind) {
  if (loaded.ok()) {
    std::printf("%s: ok (%s)\n", path.c_str(), kind);
    return true;
  }
  std::fputs(loaded.ErrorText().c_str(), stderr);
  return false;
}

}  // namespace

int RunConfig(const std::vector<std::string>& argv) {
  const ParsedArgs args("config", {}, argv);
  if (args.help()) {
    std::fputs(kUsage, stdout);
    return 0;
  }
  if (args.positionals().empty() || args.positionals().front() != "check") {
    throw UsageError("config: expected 'check FILE...'\n" + std::string(kUsage));
  }
  if (args.positionals().size() < 2) throw UsageError("config check: no FILE given");
  bool all_ok = true;
  for (std::size_t i = 1; i < args.positionals().size(); ++i) {
    const std::string& path = args.positionals()[i];
    std::string error;
    switch (io::DetectConfigKind(path, &error)) {
      case io::ConfigKind::kSensor:
        all_ok &= Report(io::LoadSensorConfig(path), path, "sensor");
        break;
      case io::ConfigKind::kEnvironment:
        all_ok &= Report(io::LoadEnvironmentConfig(path), path, "site");
        break;
      case io::ConfigKind::kFusion:
        all_ok &= Report(io::LoadFusionConfig(path), path, "fusion");
        break;
      case io::ConfigKind::kScenario:
        all_ok &= Report(io::LoadScenarioConfig(path), path, "scenario");
        break;
      case io::ConfigKind::kUnknown:
        std::fprintf(stderr, "%s\n", error.c_str());
        all_ok = false;
        break;
    }
  }
  return all_ok ? 0 : 1;
}

}  // namespace astrodeck::cli
