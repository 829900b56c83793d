// A bounded, deterministic mutation fuzzer for the project's input parsers, so that a fuzz run
// is an ordinary ctest test on any machine (no libFuzzer or clang needed; run under
// ASTRODECK_SANITIZE=ON it finds memory errors and undefined behaviour too).
//
//   astrodeck_fuzz_<group> TARGET [--iterations N] [--seed S] [--save DIR] SEED...
//
// SEEDs are files or folders of files: valid inputs to start from, and the committed corpus of
// inputs that once found a bug (tests/fuzz/corpus/TARGET), which run unmutated first. Each
// iteration takes a seed (in turn) and applies 1 to 4 mutations drawn from a PRNG seeded with
// --seed and the iteration number, so a run is reproducible and a failing iteration can be
// written out with --save and replayed as a seed.
//
// A target returns an empty string when the input was handled correctly (accepted and valid,
// or refused with a readable reason); any other text is a failure. A crash, a sanitizer report
// or an escaping exception fails the test as well.
#pragma once

#include <cstdint>
#include <functional>
#include <string>
#include <vector>

namespace astrodeck::fuzz {

// Returns "" when the input was handled correctly, else what went wrong.
using Target = std::function<std::string(const std::string& input)>;

struct TargetSpec {
  const char* name;
  bool text;  // text formats get token-level mutations too (numbers, YAML and CSV syntax)
  Target run;
  // Seeds made by the target itself (samples taken from a recording), besides the files.
  std::function<std::vector<std::string>()> builtin_seeds = nullptr;
};

// Parses the command line, runs the chosen target over the seeds and their mutations, prints a
// summary and returns the process exit code (0: no failure).
int FuzzMain(int argc, char** argv, const std::vector<TargetSpec>& targets);

// A scratch folder for targets that must read from files (removed at exit).
const std::string& ScratchDir();
// Writes `contents` to ScratchDir()/name and returns the path.
std::string WriteScratch(const std::string& name, const std::string& contents);

}  // namespace astrodeck::fuzz
