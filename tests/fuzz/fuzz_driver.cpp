#include "fuzz_driver.hpp"

#include <unistd.h>

#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <exception>
#include <filesystem>
#include <fstream>
#include <random>
#include <sstream>

namespace astrodeck::fuzz {
namespace {

namespace fs = std::filesystem;

std::string ReadFile(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  std::ostringstream text;
  text << in.rdbuf();
  return text.str();
}

// Byte values and tokens that parsers get wrong most often.
constexpr unsigned char kInterestingBytes[] = {0x00, 0x01, 0x7f, 0x80, 0xff, 0xfe, '\n', '\r', ',', ':', '-', '"'};
const char* const kInterestingTokens[] = {
    "-1", "0", "-0", "1e308", "-1e308", "1e-300", "nan", "inf", "-inf", "0x1p3", "99999999999999999999",
    "4294967296", "2147483648", "-2147483649", "3.7", "", " ", ",", ":", "\n", "- ", "{", "}", "[", "]", "'",
    "\"", "&a", "*a", "!!binary", "~", "null", "true", "0000-00-00T00:00:00.000Z", "9999-12-31T23:59:60.999Z",
    "2013-03-15T13:00:00.000Z", "\t", "#", "%", "\\u0000", "\xff\xfe",
};

class Mutator {
 public:
  Mutator(std::uint64_t seed, bool text) : rng_(seed), text_(text) {}

  std::string Mutate(std::string data, const std::vector<std::string>& seeds) {
    const int count = 1 + static_cast<int>(Below(4));
    for (int i = 0; i < count; ++i) data = MutateOnce(std::move(data), seeds);
    return data;
  }

 private:
  std::size_t Below(std::size_t n) { return n == 0 ? 0 : static_cast<std::size_t>(rng_() % n); }

  // A position inside a number, for text formats: the start of a run of digits, or random.
  std::pair<std::size_t, std::size_t> NumberSpan(const std::string& data) {
    std::vector<std::pair<std::size_t, std::size_t>> spans;
    for (std::size_t i = 0; i < data.size();) {
      if (std::isdigit(static_cast<unsigned char>(data[i])) != 0) {
        std::size_t j = i;
        while (j < data.size() && (std::isdigit(static_cast<unsigned char>(data[j])) != 0 || data[j] == '.' ||
                                   data[j] == 'e' || data[j] == '-')) {
          ++j;
        }
        spans.emplace_back(i, j - i);
        i = j;
      } else {
        ++i;
      }
    }
    if (spans.empty()) return {Below(data.size() + 1), 0};
    return spans[Below(spans.size())];
  }

  std::string MutateOnce(std::string data, const std::vector<std::string>& seeds) {
    const std::size_t kinds = text_ ? 11 : 8;
    switch (Below(kinds)) {
      case 0:  // flip a bit
        if (!data.empty()) data[Below(data.size())] ^= static_cast<char>(1u << Below(8));
        break;
      case 1:  // an interesting byte
        if (!data.empty()) data[Below(data.size())] = static_cast<char>(kInterestingBytes[Below(sizeof kInterestingBytes)]);
        break;
      case 2: {  // random bytes inserted
        std::string bytes(1 + Below(8), '\0');
        for (char& c : bytes) c = static_cast<char>(Below(256));
        data.insert(Below(data.size() + 1), bytes);
        break;
      }
      case 3:  // a range erased
        if (!data.empty()) {
          const std::size_t at = Below(data.size());
          data.erase(at, 1 + Below(std::min<std::size_t>(64, data.size() - at)));
        }
        break;
      case 4:  // a range repeated
        if (!data.empty()) {
          const std::size_t at = Below(data.size());
          const std::string piece = data.substr(at, 1 + Below(64));
          data.insert(Below(data.size() + 1), piece);
        }
        break;
      case 5:  // truncated
        data.resize(Below(data.size() + 1));
        break;
      case 6: {  // spliced with another seed
        const std::string& other = seeds[Below(seeds.size())];
        const std::size_t cut = Below(data.size() + 1);
        data = data.substr(0, cut) + other.substr(Below(other.size() + 1));
        break;
      }
      case 7:  // a 32-bit length or count field set to an extreme (binary formats)
        if (data.size() >= 4) {
          const std::uint32_t values[] = {0u, 1u, 0x7fffffffu, 0xffffffffu, 0x10000u, 0x100000u};
          const std::uint32_t v = values[Below(std::size(values))];
          const std::size_t at = Below(data.size() - 3);
          for (int b = 0; b < 4; ++b) data[at + static_cast<std::size_t>(b)] = static_cast<char>((v >> (8 * b)) & 0xff);
        }
        break;
      case 8: {  // a number replaced by an interesting token
        const auto [at, length] = NumberSpan(data);
        data.replace(at, length, kInterestingTokens[Below(std::size(kInterestingTokens))]);
        break;
      }
      case 9:  // a token inserted
        data.insert(Below(data.size() + 1), kInterestingTokens[Below(std::size(kInterestingTokens))]);
        break;
      default: {  // a line repeated (duplicate keys and rows)
        std::vector<std::string> lines;
        std::istringstream in(data);
        for (std::string line; std::getline(in, line);) lines.push_back(line);
        if (lines.empty()) break;
        const std::string line = lines[Below(lines.size())];
        lines.insert(lines.begin() + static_cast<std::ptrdiff_t>(Below(lines.size() + 1)), line);
        data.clear();
        for (const std::string& l : lines) data += l + "\n";
        break;
      }
    }
    return data;
  }

  std::mt19937_64 rng_;
  bool text_;
};

int Usage(const std::vector<TargetSpec>& targets) {
  std::string names;
  for (const TargetSpec& t : targets) names += std::string(names.empty() ? "" : ", ") + t.name;
  std::fprintf(stderr,
               "usage: fuzz TARGET [--iterations N] [--seed S] [--save DIR] SEED...\n"
               "TARGET: one of %s; SEED: files or folders of files\n",
               names.c_str());
  return 2;
}

}  // namespace

namespace {
// The scratch folder, removed when the static is destroyed at exit.
struct Scratch {
  Scratch() : path((fs::temp_directory_path() / ("astrodeck_fuzz_" + std::to_string(::getpid()))).string()) {
    fs::create_directories(path);
  }
  ~Scratch() {
    std::error_code ignored;
    fs::remove_all(path, ignored);
  }
  std::string path;
};
}  // namespace

const std::string& ScratchDir() {
  static const Scratch scratch;
  return scratch.path;
}

std::string WriteScratch(const std::string& name, const std::string& contents) {
  const std::string path = ScratchDir() + "/" + name;
  std::ofstream(path, std::ios::binary | std::ios::trunc) << contents;
  return path;
}

int FuzzMain(int argc, char** argv, const std::vector<TargetSpec>& targets) {
  if (argc < 2) return Usage(targets);
  const TargetSpec* target = nullptr;
  for (const TargetSpec& t : targets) {
    if (argv[1] == std::string(t.name)) target = &t;
  }
  if (target == nullptr) return Usage(targets);
  long long iterations = 1000;
  std::uint64_t seed = 1;
  std::string save_dir;
  std::vector<std::string> seeds;
  std::vector<std::string> seed_names;
  for (int i = 2; i < argc; ++i) {
    const std::string arg = argv[i];
    if ((arg == "--iterations" || arg == "--seed" || arg == "--save") && i + 1 < argc) {
      const std::string value = argv[++i];
      if (arg == "--iterations") iterations = std::atoll(value.c_str());
      if (arg == "--seed") seed = std::strtoull(value.c_str(), nullptr, 10);
      if (arg == "--save") save_dir = value;
      continue;
    }
    std::vector<fs::path> files;
    if (fs::is_directory(arg)) {
      for (const auto& entry : fs::directory_iterator(arg)) {
        if (entry.is_regular_file() && entry.path().filename().string()[0] != '.') files.push_back(entry.path());
      }
      std::sort(files.begin(), files.end());  // directory order differs between machines
    } else if (fs::is_regular_file(arg)) {
      files.push_back(arg);
    } else {
      std::fprintf(stderr, "fuzz %s: seed %s: no such file or folder\n", target->name, arg.c_str());
      return 2;
    }
    for (const fs::path& f : files) {
      seeds.push_back(ReadFile(f));
      seed_names.push_back(f.string());
    }
  }
  if (target->builtin_seeds) {
    for (std::string& seed_data : target->builtin_seeds()) {
      seed_names.push_back("built-in " + std::to_string(seeds.size()));
      seeds.push_back(std::move(seed_data));
    }
  }
  if (seeds.empty()) {
    std::fprintf(stderr, "fuzz %s: no seeds\n", target->name);
    return 2;
  }
  int failures = 0;
  auto check = [&](const std::string& input, const std::string& what) {
    std::string problem;
    try {
      problem = target->run(input);
    } catch (const std::exception& e) {
      problem = std::string("exception escaped: ") + e.what();
    } catch (...) {
      problem = "unknown exception escaped";
    }
    if (problem.empty()) return;
    ++failures;
    std::fprintf(stderr, "fuzz %s: %s: %s\n", target->name, what.c_str(), problem.c_str());
    if (!save_dir.empty()) {
      fs::create_directories(save_dir);
      const std::string path = save_dir + "/" + target->name + "-" + std::to_string(failures);
      std::ofstream(path, std::ios::binary) << input;
      std::fprintf(stderr, "  input saved to %s\n", path.c_str());
    }
  };
  for (std::size_t s = 0; s < seeds.size(); ++s) check(seeds[s], "seed " + seed_names[s]);
  for (long long i = 0; i < iterations; ++i) {
    Mutator mutator(seed * 0x9E3779B97F4A7C15ULL + static_cast<std::uint64_t>(i), target->text);
    const std::size_t s = static_cast<std::size_t>(i) % seeds.size();
    check(mutator.Mutate(seeds[s], seeds), "iteration " + std::to_string(i) + " (seed " + seed_names[s] + ")");
  }
  std::printf("fuzz %s: %zu seeds, %lld mutated inputs, %d failures\n", target->name, seeds.size(), iterations, failures);
  return failures == 0 ? 0 : 1;
}

}  // namespace astrodeck::fuzz
