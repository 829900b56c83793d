// What every astrodeck executable shares (the astrodeck command, astrodeck-sensor and the
// services to come): exit codes, default paths, stop signals, and the top-level guard that
// turns exceptions into messages and exit codes. Exceptions stop here: nothing below main()
// lets one escape.
#pragma once

#include <atomic>
#include <functional>
#include <string>

#include "astrodeck/app/args.hpp"

namespace astrodeck::app {

// Exit codes of every executable.
enum ExitCode : int {
  kExitOk = 0,       // success; a service stopped by SIGINT/SIGTERM
  kExitFailure = 1,  // the work failed (bad file, failed calibration, DDS set-up)
  kExitUsage = 2,    // bad command line (unknown option, out-of-range argument)
};

// The navigation catalog: $ASTRODECK_CATALOG, else the one in the source tree's data/.
std::string DefaultCatalogPath();
// (The identification database cache's default is io::DefaultCacheDir(), beside the cache.)

// Installs SIGINT and SIGTERM handlers that set the returned flag (once; later calls return
// the same flag). Services poll it.
const std::atomic<bool>& StopOnSignals();

// Runs `body` and returns its exit code. A UsageError (args.hpp) prints
// "<usage_prefix><what>" on stderr and gives kExitUsage; any other std::exception prints
// "<program>: error: <what>" and gives kExitFailure.
int RunGuarded(const std::string& program, const std::string& usage_prefix, const std::function<int()>& body);

}  // namespace astrodeck::app
