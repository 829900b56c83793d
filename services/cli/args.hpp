// Minimal command-line parsing for the astrodeck subcommands: declared options only,
// "--name VALUE" or "--name=VALUE", positionals, and a UsageError naming the argument.
#pragma once

#include <map>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

namespace astrodeck::cli {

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
};

class ParsedArgs {
 public:
  // Throws UsageError for an undeclared option or a missing value.
  ParsedArgs(const std::string& command, const std::vector<OptionSpec>& specs,
             const std::vector<std::string>& argv);

  bool Flag(const std::string& name) const;
  std::optional<std::string> Value(const std::string& name) const;
  std::string Required(const std::string& name) const;
  // Parses a number in [lo, hi]; throws UsageError naming the option otherwise.
  std::optional<double> Number(const std::string& name, double lo, double hi,
                               const std::string& unit = "") const;
  const std::vector<std::string>& positionals() const { return positionals_; }
  bool help() const { return help_; }

 private:
  std::string command_;
  std::map<std::string, std::string> values_;
  std::vector<std::string> positionals_;
  bool help_ = false;
};

std::string FormatOptions(const std::vector<OptionSpec>& specs);

}  // namespace astrodeck::cli
