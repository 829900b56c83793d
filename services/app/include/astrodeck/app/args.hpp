// Command-line parsing for every astrodeck executable (the astrodeck subcommands and the
// services): declared options only, "--name VALUE" or "--name=VALUE", positionals, and a
// UsageError naming the argument and the allowed range.
#pragma once

#include <map>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

namespace astrodeck::app {

// A usage error: exit code 2.
class UsageError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// A failure while doing the work: exit code 1.
class Failure : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

struct OptionSpec {
  std::string name;  // without the leading "--"
  std::string value_name;  // empty for a flag
  std::string help;
  bool repeatable = false;  // may be given several times (Values()); else the last one wins
};

class ParsedArgs {
 public:
  // Throws UsageError for an undeclared option or a missing value. `command` starts every
  // message ("calibrate: ..."); `help_hint` is where an unknown option points the user
  // (default "astrodeck <command> --help").
  ParsedArgs(const std::string& command, const std::vector<OptionSpec>& specs,
             const std::vector<std::string>& argv, const std::string& help_hint = "");

  bool Flag(const std::string& name) const;
  std::optional<std::string> Value(const std::string& name) const;
  // Every value of a repeatable option, in command-line order.
  std::vector<std::string> Values(const std::string& name) const;
  std::string Required(const std::string& name) const;
  // Parses a number in [lo, hi]; throws UsageError naming the option otherwise.
  std::optional<double> Number(const std::string& name, double lo, double hi,
                               const std::string& unit = "") const;
  // A whole number in [lo, hi] ("3.7", "2e3" and "0x10" are refused); throws UsageError.
  std::optional<long long> Integer(const std::string& name, long long lo, long long hi) const;
  const std::vector<std::string>& positionals() const { return positionals_; }
  bool help() const { return help_; }

 private:
  std::string command_;
  std::map<std::string, std::string> values_;
  std::map<std::string, std::vector<std::string>> repeated_;
  std::vector<std::string> positionals_;
  bool help_ = false;
};

std::string FormatOptions(const std::vector<OptionSpec>& specs);

}  // namespace astrodeck::app
