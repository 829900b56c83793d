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

// `args` is passed through the shell after the executable's path.
inline RunResult RunAstrodeck(const std::string& args) {
  const std::string base = ::testing::TempDir() + "astrodeck_cli_" + std::to_string(::getpid());
  const std::string command =
      std::string(ASTRODECK_EXE) + " " + args + " >" + base + ".out 2>" + base + ".err";
  const int status = std::system(command.c_str());
  RunResult result;
  result.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  result.out = Slurp(base + ".out");
  result.err = Slurp(base + ".err");
  return result;
}

}  // namespace astrodeck::testing
