// Defaults shared by several subcommands.
#pragma once

#include <cstdlib>
#include <string>

namespace astrodeck::cli {

// The catalog: $ASTRODECK_CATALOG, else the one in the source tree's data/.
inline std::string DefaultCatalogPath() {
  const char* env = std::getenv("ASTRODECK_CATALOG");
  return env != nullptr && *env != '\0' ? env : ASTRODECK_DEFAULT_CATALOG;
}

}  // namespace astrodeck::cli
