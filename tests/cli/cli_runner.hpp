// Runs the astrodeck executable as a real process and captures exit code, stdout, stderr.
#pragma once

#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cstdlib>
#include <fstream>
#include <sstream>
#include <string>

namespace astrodeck::testing {

struct RunResult {
  int exit_code = -1;
  std::string out;
  std::string err;
};

inline std::string Slurp(const std::string& path) {
  std::ifstream in(path);
  std::stringstream buffer;
  buffer << in.rdbuf();
  return buffer.str();
}

// `command` is run by the shell, its stdout and stderr captured.
inline RunResult RunCommand(const std::string& command) {
  const std::string base = ::testing::TempDir() + "astrodeck_cli_" + std::to_string(::getpid());
  const int status = std::system((command + " >" + base + ".out 2>" + base + ".err").c_str());
  RunResult result;
  result.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  result.out = Slurp(base + ".out");
  result.err = Slurp(base + ".err");
  return result;
}

// `args` is passed through the shell after the executable's path.
inline RunResult RunAstrodeck(const std::string& args) { return RunCommand(std::string(ASTRODECK_EXE) + " " + args); }

}  // namespace astrodeck::testing
