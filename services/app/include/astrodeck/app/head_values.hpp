// HEAD=VALUE options (`--input A1=DIR`, `--calibration A2=FILE`) of the commands and services
// that take one value per sensor head.
#pragma once

#include <map>
#include <string>
#include <vector>

#include "astrodeck/app/args.hpp"
#include "astrodeck/core/config.hpp"

namespace astrodeck::app {

// Every value of the repeatable `option`, by head. Throws UsageError ("<command>: --option
// ...") for a value that is not HEAD=VALUE, a head given twice, or a head not in `heads`.
inline std::map<SensorId, std::string> HeadValues(const ParsedArgs& args, const std::string& option,
                                                 const std::vector<SensorId>& heads, const std::string& command) {
  std::map<SensorId, std::string> out;
  for (const std::string& text : args.Values(option)) {
    const std::size_t equals = text.find('=');
    SensorId head{};
    if (equals == std::string::npos || !ParseSensorId(text.substr(0, equals), &head) || equals + 1 == text.size()) {
      throw UsageError(command + ": --" + option + " '" + text + "': expected HEAD=VALUE with HEAD " + kSensorIdAllowed);
    }
    bool configured = false;
    for (SensorId h : heads) configured |= h == head;
    if (!configured) throw UsageError(command + ": --" + option + " " + SensorIdName(head) + ": not a head of the fusion file");
    if (!out.emplace(head, text.substr(equals + 1)).second) {
      throw UsageError(command + ": --" + option + " " + SensorIdName(head) + " given twice");
    }
  }
  return out;
}

}  // namespace astrodeck::app
