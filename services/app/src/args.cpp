#include "astrodeck/app/args.hpp"

#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <sstream>

namespace astrodeck::app {

ParsedArgs::ParsedArgs(const std::string& command, const std::vector<OptionSpec>& specs,
                       const std::vector<std::string>& argv, const std::string& help_hint)
    : command_(command) {
  const std::string hint = help_hint.empty() ? "astrodeck " + command + " --help" : help_hint;
  auto find_spec = [&](const std::string& name) -> const OptionSpec* {
    for (const OptionSpec& spec : specs) {
      if (spec.name == name) return &spec;
    }
    return nullptr;
  };
  for (std::size_t i = 0; i < argv.size(); ++i) {
    const std::string& arg = argv[i];
    if (arg == "-h" || arg == "--help") {
      help_ = true;
      continue;
    }
    if (arg.size() < 3 || arg.compare(0, 2, "--") != 0) {
      positionals_.push_back(arg);
      continue;
    }
    std::string name = arg.substr(2);
    std::optional<std::string> inline_value;
    const std::size_t equals = name.find('=');
    if (equals != std::string::npos) {
      inline_value = name.substr(equals + 1);
      name = name.substr(0, equals);
    }
    const OptionSpec* spec = find_spec(name);
    if (spec == nullptr) {
      throw UsageError(command_ + ": unknown option --" + name + " (see " + hint + ")");
    }
    if (spec->value_name.empty()) {
      if (inline_value) throw UsageError(command_ + ": --" + name + " takes no value");
      values_[name] = "";
      continue;
    }
    if (inline_value) {
      values_[name] = *inline_value;
    } else if (i + 1 < argv.size()) {
      values_[name] = argv[++i];
    } else {
      throw UsageError(command_ + ": --" + name + " needs a value " + spec->value_name);
    }
    if (spec->repeatable) repeated_[name].push_back(values_[name]);
  }
}

bool ParsedArgs::Flag(const std::string& name) const { return values_.count(name) != 0; }

std::optional<std::string> ParsedArgs::Value(const std::string& name) const {
  const auto found = values_.find(name);
  if (found == values_.end()) return std::nullopt;
  return found->second;
}

std::vector<std::string> ParsedArgs::Values(const std::string& name) const {
  const auto found = repeated_.find(name);
  if (found == repeated_.end()) return {};
  return found->second;
}

std::string ParsedArgs::Required(const std::string& name) const {
  const auto value = Value(name);
  if (!value) throw UsageError(command_ + ": missing required option --" + name);
  return *value;
}

std::optional<double> ParsedArgs::Number(const std::string& name, double lo, double hi,
                                         const std::string& unit) const {
  const auto text = Value(name);
  if (!text) return std::nullopt;
  errno = 0;
  char* end = nullptr;
  const double value = std::strtod(text->c_str(), &end);
  std::ostringstream range;
  range << "[" << lo << ", " << hi << "]" << (unit.empty() ? "" : " " + unit);
  if (text->empty() || end == nullptr || *end != '\0' || errno == ERANGE || !std::isfinite(value)) {
    throw UsageError(command_ + ": --" + name + " '" + *text + "' is not a number; allowed " +
                     range.str());
  }
  if (value < lo || value > hi) {
    throw UsageError(command_ + ": --" + name + " " + *text + " is out of range; allowed " +
                     range.str());
  }
  return value;
}

std::optional<long long> ParsedArgs::Integer(const std::string& name, long long lo, long long hi) const {
  const auto text = Value(name);
  if (!text) return std::nullopt;
  const std::string range = "[" + std::to_string(lo) + ", " + std::to_string(hi) + "]";
  errno = 0;
  char* end = nullptr;
  const long long value = std::strtoll(text->c_str(), &end, 10);
  if (text->empty() || end == nullptr || *end != '\0' || errno == ERANGE) {
    throw UsageError(command_ + ": --" + name + " '" + *text + "' is not a whole number; allowed " + range);
  }
  if (value < lo || value > hi) {
    throw UsageError(command_ + ": --" + name + " " + *text + " is out of range; allowed " + range);
  }
  return value;
}

std::string FormatOptions(const std::vector<OptionSpec>& specs) {
  std::ostringstream out;
  for (const OptionSpec& spec : specs) {
    std::string left = "  --" + spec.name + (spec.value_name.empty() ? "" : " " + spec.value_name);
    if (left.size() < 28) left.resize(28, ' ');
    else left += "  ";
    out << left << spec.help << "\n";
  }
  out << "  -h, --help                show this help\n";
  return out.str();
}

}  // namespace astrodeck::app
