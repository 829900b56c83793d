#pragma once

#include <string>
#include <vector>

#include "astrodeck/app/args.hpp"
#include "astrodeck/app/program.hpp"

namespace astrodeck::cli {

// The shared executable pieces (services/app), used unqualified by every command.
using app::Failure;
using app::FormatOptions;
using app::OptionSpec;
using app::ParsedArgs;
using app::UsageError;

// A subcommand: returns the process exit code (0 success, 1 failure). Usage problems are
// thrown as UsageError and become exit code 2 in main().
struct Command {
  const char* name;
  const char* summary;
  int (*run)(const std::vector<std::string>& args);
};

int RunConfig(const std::vector<std::string>& args);
int RunGeometry(const std::vector<std::string>& args);
int RunObserve(const std::vector<std::string>& args);
int RunTopics(const std::vector<std::string>& args);
int RunSimulate(const std::vector<std::string>& args);
int RunSolve(const std::vector<std::string>& args);
int RunFuse(const std::vector<std::string>& args);
int RunCalibrate(const std::vector<std::string>& args);
int RunCalibration(const std::vector<std::string>& args);
int RunRecord(const std::vector<std::string>& args);
int RunReplay(const std::vector<std::string>& args);
int RunReport(const std::vector<std::string>& args);
int RunEarthOrientation(const std::vector<std::string>& args);

}  // namespace astrodeck::cli
