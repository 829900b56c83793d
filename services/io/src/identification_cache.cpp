#include "astrodeck/io/identification_cache.hpp"

#include <chrono>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <sstream>
#include <type_traits>

#include "astrodeck/core/hash.hpp"
#include "astrodeck/io/atomic_file.hpp"
#include "astrodeck/io/frame_folder.hpp"

namespace astrodeck::io {
namespace {

constexpr char kMagic[8] = {'A', 'D', 'I', 'D', 'D', 'B', '\0', '\1'};
constexpr std::uint32_t kFormatVersion = 1;

using Fnv1a = Fnv1a64;

class Writer {
 public:
  template <typename T>
  void Value(const T& value) {
    static_assert(std::is_trivially_copyable_v<T>);
    bytes_.append(reinterpret_cast<const char*>(&value), sizeof value);
  }
  template <typename T>
  void Array(const std::vector<T>& values) {
    Value(static_cast<std::uint64_t>(values.size()));
    for (const T& v : values) Value(v);
  }
  std::string& bytes() { return bytes_; }

 private:
  std::string bytes_;
};

class Reader {
 public:
  explicit Reader(const std::string& bytes, std::size_t end) : bytes_(bytes), end_(end) {}
  template <typename T>
  bool Value(T* value) {
    if (pos_ + sizeof(T) > end_) return false;
    std::memcpy(value, bytes_.data() + pos_, sizeof(T));
    pos_ += sizeof(T);
    return true;
  }
  template <typename T>
  bool Array(std::vector<T>* values) {
    std::uint64_t count = 0;
    if (!Value(&count) || count > (end_ - pos_) / sizeof(T)) return false;
    values->resize(count);
    for (T& v : *values) Value(&v);
    return true;
  }
  bool AtEnd() const { return pos_ == end_; }

 private:
  const std::string& bytes_;
  std::size_t end_;
  std::size_t pos_ = 0;
};

// On-disk star record: IdentificationStar with fixed-size fields.
struct DiskStar {
  std::uint32_t hip;
  std::uint32_t pad;
  std::uint64_t catalog_index;
  double u[3];
  double v_mag;
};

}  // namespace

std::uint64_t IdentificationCacheKey(const StarCatalog& catalog, const NavigationStarParams& params,
                                     double max_separation_rad) {
  Fnv1a hash;
  hash.AddValue(kFormatVersion);
  hash.AddValue(static_cast<std::uint64_t>(catalog.size()));
  for (const CatalogStar& s : catalog) {
    hash.AddValue(s.hip);
    hash.AddValue(s.component);
    hash.AddValue(s.ra_rad);
    hash.AddValue(s.dec_rad);
    hash.AddValue(s.pm_ra_cosdec_mas_per_yr);
    hash.AddValue(s.pm_dec_mas_per_yr);
    hash.AddValue(s.parallax_mas);
    hash.AddValue(s.v_mag);
    hash.AddValue(s.flags);
  }
  hash.AddValue(params.magnitude_limit);
  hash.AddValue(params.min_separation_rad);
  hash.AddValue(params.dominance_mag);
  hash.AddValue(params.exclude_flags);
  hash.AddValue(max_separation_rad);
  return hash.value();
}

std::string DefaultCacheDir() {
  if (const char* dir = std::getenv("ASTRODECK_CACHE_DIR"); dir != nullptr && *dir != '\0') return dir;
  if (const char* xdg = std::getenv("XDG_CACHE_HOME"); xdg != nullptr && *xdg != '\0') {
    return std::string(xdg) + "/astrodeck";
  }
  if (const char* home = std::getenv("HOME"); home != nullptr && *home != '\0') {
    return std::string(home) + "/.cache/astrodeck";
  }
  return "/tmp/astrodeck-cache";
}

std::string SerializeIdentificationDatabase(const IdentificationDatabase& database, std::uint64_t key) {
  Writer out;
  out.bytes().append(kMagic, sizeof kMagic);
  out.Value(kFormatVersion);
  out.Value(key);
  std::vector<DiskStar> stars;
  stars.reserve(database.stars.size());
  for (const IdentificationStar& s : database.stars) {
    stars.push_back({s.hip, 0u, static_cast<std::uint64_t>(s.catalog_index), {s.u_icrs.x(), s.u_icrs.y(), s.u_icrs.z()},
                     s.v_mag});
  }
  out.Array(stars);
  out.Array(database.pairs);
  out.Value(database.max_separation_rad);
  out.Value(database.k_start_rad);
  out.Value(database.k_step_rad);
  out.Array(database.k_vector);
  out.Array(database.neighbour_offsets);
  out.Array(database.neighbours);
  out.Value(database.density_per_sr);
  Fnv1a hash;
  hash.Add(out.bytes().data(), out.bytes().size());
  out.Value(hash.value());
  return std::move(out.bytes());
}

bool DeserializeIdentificationDatabase(const std::string& bytes, std::uint64_t expected_key,
                                       IdentificationDatabase* database, std::string* error) {
  constexpr std::size_t kHashSize = sizeof(std::uint64_t);
  if (bytes.size() < sizeof kMagic + kHashSize || std::memcmp(bytes.data(), kMagic, sizeof kMagic) != 0) {
    *error = "not an astrodeck identification database";
    return false;
  }
  const std::size_t body = bytes.size() - kHashSize;
  Fnv1a hash;
  hash.Add(bytes.data(), body);
  std::uint64_t stored_hash = 0;
  std::memcpy(&stored_hash, bytes.data() + body, kHashSize);
  if (stored_hash != hash.value()) {
    *error = "checksum mismatch (truncated or corrupt file)";
    return false;
  }
  Reader in(bytes, body);
  char magic[sizeof kMagic];
  for (char& c : magic) in.Value(&c);
  std::uint32_t version = 0;
  std::uint64_t key = 0;
  if (!in.Value(&version) || version != kFormatVersion) {
    *error = "format version " + std::to_string(version) + ", expected " + std::to_string(kFormatVersion);
    return false;
  }
  if (!in.Value(&key) || key != expected_key) {
    *error = "key mismatch (built from another catalog or other parameters)";
    return false;
  }
  IdentificationDatabase db;
  std::vector<DiskStar> stars;
  const bool read = in.Array(&stars) && in.Array(&db.pairs) && in.Value(&db.max_separation_rad) &&
                    in.Value(&db.k_start_rad) && in.Value(&db.k_step_rad) && in.Array(&db.k_vector) &&
                    in.Array(&db.neighbour_offsets) && in.Array(&db.neighbours) && in.Value(&db.density_per_sr) &&
                    in.AtEnd();
  if (!read) {
    *error = "inconsistent array sizes";
    return false;
  }
  db.stars.reserve(stars.size());
  for (const DiskStar& s : stars) {
    db.stars.push_back({s.hip, static_cast<std::size_t>(s.catalog_index), Vec3(s.u[0], s.u[1], s.u[2]), s.v_mag});
  }
  // Structural checks: every index inside its array.
  const std::size_t n = db.stars.size();
  bool consistent = db.neighbour_offsets.size() == n + 1 && db.k_vector.size() == db.pairs.size() + 1 &&
                    (n == 0 || db.neighbour_offsets.back() == db.neighbours.size());
  for (const StarPairEntry& p : db.pairs) consistent = consistent && p.a < n && p.b < n;
  for (std::uint32_t s : db.neighbours) consistent = consistent && s < n;
  for (std::uint32_t k : db.k_vector) consistent = consistent && k <= db.pairs.size();
  if (!consistent) {
    *error = "indices out of range";
    return false;
  }
  *database = std::move(db);
  return true;
}

CachedDatabase LoadOrBuildIdentificationDatabase(const StarCatalog& catalog, const NavigationStarParams& params,
                                                 double max_separation_rad, const std::string& cache_dir) {
  const auto start = std::chrono::steady_clock::now();
  CachedDatabase result;
  auto finish = [&]() {
    result.elapsed_ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count();
    return std::move(result);
  };
  if (!cache_dir.empty()) {
    const std::uint64_t key = IdentificationCacheKey(catalog, params, max_separation_rad);
    char name[40];
    std::snprintf(name, sizeof name, "iddb-%016llx.bin", static_cast<unsigned long long>(key));
    result.path = cache_dir + "/" + name;
    std::ifstream file(result.path, std::ios::binary);
    if (file) {
      std::ostringstream contents;
      contents << file.rdbuf();
      std::string error;
      if (DeserializeIdentificationDatabase(contents.str(), key, &result.database, &error)) {
        result.from_cache = true;
        return finish();
      }
      result.note = result.path + ": " + error + "; rebuilt";
    }
    result.database = BuildIdentificationDatabase(catalog, params, max_separation_rad);
    std::string error;
    if (!MakeDirectories(cache_dir, &error) ||
        !WriteFileAtomic(result.path, SerializeIdentificationDatabase(result.database, key), &error)) {
      result.note += (result.note.empty() ? "" : "; ") + std::string("cache not written: ") + error;
    }
    return finish();
  }
  result.database = BuildIdentificationDatabase(catalog, params, max_separation_rad);
  return finish();
}

}  // namespace astrodeck::io
