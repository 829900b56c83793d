// Internal: a small reader over yaml-cpp nodes that records key positions and turns every
// problem into a ConfigError instead of an exception.
#pragma once

#include <yaml-cpp/yaml.h>

#include <cstdint>
#include <map>
#include <set>
#include <string>
#include <vector>

#include "astrodeck/core/config.hpp"
#include "astrodeck/io/config_loader.hpp"

namespace astrodeck::io::detail {

// A path that is a regular file (following links), with its size; false with why not (missing,
// a device such as /dev/zero, a pipe, a folder).
bool RegularFileSize(const std::string& path, std::uintmax_t* bytes, std::string* why);

class YamlContext {
 public:
  explicit YamlContext(std::string file) : file_(std::move(file)) {}

  void AddError(const YAML::Mark& mark, const std::string& key, const std::string& value,
                const std::string& problem, const std::string& allowed);
  void RememberMark(const std::string& path, const YAML::Mark& mark) { marks_[path] = mark; }
  // Adds the issues of a struct's Validate(), located at the closest recorded key.
  void AddValidationIssues(const ConfigIssues& issues, const std::string& prefix);

  const std::string& file() const { return file_; }
  std::vector<ConfigError> TakeErrors() { return std::move(errors_); }

 private:
  std::string file_;
  std::vector<ConfigError> errors_;
  std::map<std::string, YAML::Mark> marks_;
};

// Reads the keys of one YAML map. Every key read or declared is "known"; Finish() reports
// any other key as unknown, which catches misspelt keys that would silently take defaults.
// A key given twice in the map is an error at construction (both lines named).
class MapReader {
 public:
  MapReader(YamlContext* context, const YAML::Node& node, std::string path);

  bool valid() const { return valid_; }
  bool Has(const char* key) const;

  bool Read(const char* key, double* out, bool required);
  bool Read(const char* key, int* out, bool required);
  bool Read(const char* key, std::uint32_t* out, bool required);
  bool Read(const char* key, std::string* out, bool required);
  bool Read(const char* key, bool* out, bool required);

  // A nested map; the returned reader is invalid (and reads nothing) when absent.
  MapReader Map(const char* key, bool required);
  // A nested sequence; empty node when absent or not a sequence (error reported).
  YAML::Node Sequence(const char* key, bool required);

  std::string PathOf(const char* key) const;
  // Position of the key's value, or a null mark when absent.
  YAML::Mark MarkOf(const char* key) const;
  YamlContext* context() const { return context_; }
  void Finish();

 private:
  YAML::Node Lookup(const char* key, bool required);

  YamlContext* context_;
  YAML::Node node_;
  std::string path_;
  bool valid_ = false;
  std::set<std::string> known_;
};

// Readers of the structs that several files share (config/site.yaml, scenarios, a frame
// folder's session.yaml). `all_required`: every key must be present (session.yaml) rather
// than only the ones without a sensible default. ReadSite leaves Finish() to the caller,
// whose map may hold more keys (a scenario's track).
void ReadSite(MapReader& site, SiteConfig* out, bool all_required = false);
void ReadWeather(MapReader weather, WeatherConfig* out, bool all_required = false);
void ReadEarthOrientation(MapReader eop, EarthOrientationConfig* out, bool all_required = false);

// A configuration is a few kB: a larger file is refused before it is parsed (a 50 MB list
// would take minutes and gigabytes). Truth files of long simulated runs pass their own cap.
inline constexpr std::size_t kMaxConfigBytes = 1u << 20;

// Loads the document or reports why not (file missing, not a regular file, larger than
// max_bytes, syntax error, not a map).
bool LoadDocument(YamlContext* context, const std::string* yaml_text, YAML::Node* root,
                  std::size_t max_bytes = kMaxConfigBytes);

}  // namespace astrodeck::io::detail
