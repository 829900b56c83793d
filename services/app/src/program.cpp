#include "astrodeck/app/program.hpp"

#include <csignal>
#include <cstdio>
#include <cstdlib>
#include <exception>

namespace astrodeck::app {
namespace {

std::atomic<bool> g_stop{false};

extern "C" void OnStopSignal(int) { g_stop.store(true); }

}  // namespace

std::string DefaultCatalogPath() {
  const char* env = std::getenv("ASTRODECK_CATALOG");
  return env != nullptr && *env != '\0' ? env : ASTRODECK_DEFAULT_CATALOG;
}

const std::atomic<bool>& StopOnSignals() {
  static const bool installed = [] {
    struct sigaction action = {};
    action.sa_handler = OnStopSignal;
    sigemptyset(&action.sa_mask);
    ::sigaction(SIGINT, &action, nullptr);
    ::sigaction(SIGTERM, &action, nullptr);
    return true;
  }();
  (void)installed;
  return g_stop;
}

int RunGuarded(const std::string& program, const std::string& usage_prefix, const std::function<int()>& body) {
  try {
    return body();
  } catch (const UsageError& e) {
    std::fprintf(stderr, "%s%s\n", usage_prefix.c_str(), e.what());
    return kExitUsage;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "%s: error: %s\n", program.c_str(), e.what());
    return kExitFailure;
  }
}

}  // namespace astrodeck::app
