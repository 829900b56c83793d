#include "yaml_reader.hpp"

#include <sys/stat.h>

#include <cerrno>
#include <cstring>
#include <fstream>
#include <sstream>

namespace astrodeck::io {

namespace detail {

bool RegularFileSize(const std::string& path, std::uintmax_t* bytes, std::string* why) {
  struct stat info {};
  if (::stat(path.c_str(), &info) != 0) {
    *why = std::string("cannot open: ") + std::strerror(errno);
    return false;
  }
  if (!S_ISREG(info.st_mode)) {
    *why = "not a regular file (a device, pipe or folder is never read)";
    return false;
  }
  *bytes = static_cast<std::uintmax_t>(info.st_size);
  return true;
}

void YamlContext::AddError(const YAML::Mark& mark, const std::string& key,
                           const std::string& value, const std::string& problem,
                           const std::string& allowed) {
  ConfigError error;
  error.file = file_;
  // yaml-cpp marks are 0-based, and -1 for a null mark.
  error.line = mark.line >= 0 ? mark.line + 1 : 0;
  error.column = mark.column >= 0 ? mark.column + 1 : 0;
  error.key = key;
  error.value = value;
  error.problem = problem;
  error.allowed = allowed;
  errors_.push_back(std::move(error));
}

void YamlContext::AddValidationIssues(const ConfigIssues& issues, const std::string& prefix) {
  for (const ConfigIssue& issue : issues) {
    const std::string full = prefix.empty() ? issue.key : prefix + "." + issue.key;
    // Walk up the dotted path to the closest key whose position was recorded.
    std::string probe = full;
    YAML::Mark mark = YAML::Mark::null_mark();
    while (!probe.empty()) {
      const auto found = marks_.find(probe);
      if (found != marks_.end()) {
        mark = found->second;
        break;
      }
      const std::size_t cut = probe.find_last_of(".[");
      probe = cut == std::string::npos ? std::string() : probe.substr(0, cut);
    }
    AddError(mark, full, issue.value, "out of range", issue.allowed);
  }
}

MapReader::MapReader(YamlContext* context, const YAML::Node& node, std::string path)
    : context_(context), node_(node), path_(std::move(path)) {
  valid_ = node_.IsDefined() && node_.IsMap();
  if (!valid_) return;
  // yaml-cpp keeps every entry of a map but looks a key up by its first one, so a repeated
  // key would silently lose its later value: refuse it, naming both lines.
  std::map<std::string, YAML::Mark> first;
  for (const auto& entry : node_) {
    if (!entry.first.IsScalar()) continue;
    const std::string key = entry.first.Scalar();
    const auto [found, inserted] = first.emplace(key, entry.first.Mark());
    if (!inserted) {
      context_->AddError(entry.first.Mark(), PathOf(key.c_str()), "",
                         "duplicate key (first on line " + std::to_string(found->second.line + 1) + ")",
                         "each key once per map");
    }
  }
}

std::string MapReader::PathOf(const char* key) const {
  return path_.empty() ? std::string(key) : path_ + "." + key;
}

YAML::Mark MapReader::MarkOf(const char* key) const {
  if (!valid_ || !node_[key].IsDefined()) return YAML::Mark::null_mark();
  return node_[key].Mark();
}

bool MapReader::Has(const char* key) const { return valid_ && node_[key].IsDefined(); }

YAML::Node MapReader::Lookup(const char* key, bool required) {
  known_.insert(key);
  if (!valid_) return YAML::Node(YAML::NodeType::Undefined);
  YAML::Node child = node_[key];
  if (child.IsDefined() && child.IsNull()) {
    // "key:" with nothing after it would silently take the default (or count as missing).
    // A null value's mark is where the next token starts: name the key's line instead.
    YAML::Mark mark = child.Mark();
    for (const auto& entry : node_) {
      if (entry.first.IsScalar() && entry.first.Scalar() == key) mark = entry.first.Mark();
    }
    context_->AddError(mark, PathOf(key), "", "empty value", "a value, or leave the key out for its default");
    return YAML::Node(YAML::NodeType::Undefined);
  }
  if (!child.IsDefined()) {
    if (required) {
      context_->AddError(node_.Mark(), PathOf(key), "", "missing required key", "");
    }
    return YAML::Node(YAML::NodeType::Undefined);
  }
  context_->RememberMark(PathOf(key), child.Mark());
  return child;
}

namespace {

template <typename T>
bool Convert(YamlContext* context, const YAML::Node& child, const std::string& path,
             const char* expected, T* out) {
  if (!child.IsScalar()) {
    context->AddError(child.Mark(), path, "", std::string("expected ") + expected, "");
    return false;
  }
  try {
    *out = child.as<T>();
    return true;
  } catch (const YAML::Exception&) {
    context->AddError(child.Mark(), path, "\"" + child.Scalar() + "\"",
                      std::string("not ") + expected, "");
    return false;
  }
}

}  // namespace

bool MapReader::Read(const char* key, double* out, bool required) {
  const YAML::Node child = Lookup(key, required);
  return child.IsDefined() && Convert(context_, child, PathOf(key), "a number", out);
}

bool MapReader::Read(const char* key, int* out, bool required) {
  const YAML::Node child = Lookup(key, required);
  return child.IsDefined() && Convert(context_, child, PathOf(key), "an integer", out);
}

bool MapReader::Read(const char* key, std::uint32_t* out, bool required) {
  const YAML::Node child = Lookup(key, required);
  if (!child.IsDefined()) return false;
  long long wide = 0;
  if (!Convert(context_, child, PathOf(key), "an integer", &wide)) return false;
  if (wide < 0 || wide > 0xffffffffLL) {
    context_->AddError(child.Mark(), PathOf(key), std::to_string(wide), "out of range",
                       "[0, 4294967295]");
    return false;
  }
  *out = static_cast<std::uint32_t>(wide);
  return true;
}

bool MapReader::Read(const char* key, std::string* out, bool required) {
  const YAML::Node child = Lookup(key, required);
  return child.IsDefined() && Convert(context_, child, PathOf(key), "a string", out);
}

bool MapReader::Read(const char* key, bool* out, bool required) {
  const YAML::Node child = Lookup(key, required);
  return child.IsDefined() && Convert(context_, child, PathOf(key), "true or false", out);
}

MapReader MapReader::Map(const char* key, bool required) {
  YAML::Node child = Lookup(key, required);
  if (child.IsDefined() && !child.IsMap()) {
    context_->AddError(child.Mark(), PathOf(key), "", "expected a map of keys", "");
    child = YAML::Node(YAML::NodeType::Undefined);
  }
  return MapReader(context_, child, PathOf(key));
}

YAML::Node MapReader::Sequence(const char* key, bool required) {
  YAML::Node child = Lookup(key, required);
  if (child.IsDefined() && !child.IsSequence()) {
    context_->AddError(child.Mark(), PathOf(key), "", "expected a list", "");
    return YAML::Node(YAML::NodeType::Undefined);
  }
  return child;
}

void MapReader::Finish() {
  if (!valid_) return;
  for (const auto& entry : node_) {
    const std::string key = entry.first.Scalar();
    if (known_.count(key) == 0) {
      std::string allowed;
      for (const std::string& k : known_) allowed += (allowed.empty() ? "" : ", ") + k;
      context_->AddError(entry.first.Mark(), PathOf(key.c_str()), "", "unknown key",
                         "one of " + allowed);
    }
  }
}

bool LoadDocument(YamlContext* context, const std::string* yaml_text, YAML::Node* root, std::size_t max_bytes) {
  const auto too_large = [&](std::size_t bytes) {
    context->AddError(YAML::Mark::null_mark(), "", std::to_string(bytes) + " bytes", "file too large",
                      "at most " + std::to_string(max_bytes) + " bytes");
    return false;
  };
  try {
    if (yaml_text != nullptr) {
      if (yaml_text->size() > max_bytes) return too_large(yaml_text->size());
      *root = YAML::Load(*yaml_text);
    } else {
      std::string why;
      std::uintmax_t bytes = 0;
      if (!RegularFileSize(context->file(), &bytes, &why)) {
        context->AddError(YAML::Mark::null_mark(), "", "", why, "a regular file");
        return false;
      }
      if (bytes > max_bytes) return too_large(static_cast<std::size_t>(bytes));
      std::ifstream in(context->file());
      if (!in) {
        context->AddError(YAML::Mark::null_mark(), "", "",
                          std::string("cannot open: ") + std::strerror(errno), "");
        return false;
      }
      *root = YAML::Load(in);
    }
  } catch (const YAML::ParserException& e) {
    context->AddError(e.mark, "", "", "YAML syntax error: " + e.msg, "");
    return false;
  }
  if (!root->IsMap()) {
    context->AddError(root->Mark(), "", "", "expected a map of keys at the top level", "");
    return false;
  }
  return true;
}

}  // namespace detail
}  // namespace astrodeck::io
