#include "astrodeck/io/loaded.hpp"

#include <sstream>

namespace astrodeck::io {

std::string ConfigError::ToString() const {
  std::ostringstream out;
  out << file;
  if (line > 0) {
    out << ":" << line;
    if (column > 0) out << ":" << column;
  }
  out << ": ";
  if (!key.empty()) out << key << ": ";
  out << problem;
  if (!value.empty() || !allowed.empty()) {
    out << " (";
    if (!value.empty()) out << "value " << value;
    if (!value.empty() && !allowed.empty()) out << "; ";
    if (!allowed.empty()) out << "allowed " << allowed;
    out << ")";
  }
  return out.str();
}

}  // namespace astrodeck::io
