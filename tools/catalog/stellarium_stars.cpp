#include "stellarium_stars.hpp"

#include <algorithm>
#include <cerrno>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <iterator>
#include <sstream>

namespace astrodeck::tools {
namespace {

constexpr std::size_t kHeaderBytes = 32;
constexpr std::size_t kRecordBytes = 28;
constexpr int kMaxLevel = 7;  // 327,680 zones; the files in use have levels 0..2

std::uint32_t U32(const unsigned char* p) {
  return static_cast<std::uint32_t>(p[0]) | (static_cast<std::uint32_t>(p[1]) << 8) |
         (static_cast<std::uint32_t>(p[2]) << 16) | (static_cast<std::uint32_t>(p[3]) << 24);
}
std::int32_t I32(const unsigned char* p) {
  const std::uint32_t u = U32(p);
  std::int32_t value;
  std::memcpy(&value, &u, sizeof(value));
  return value;
}

std::string Hex(std::uint32_t value) {
  char buffer[16];
  std::snprintf(buffer, sizeof(buffer), "0x%08x", value);
  return buffer;
}

struct Zone {
  Vec3 center;
  Vec3 axis0;
  Vec3 axis1;
};

}  // namespace

std::vector<std::array<Vec3, 3>> StellariumZoneTriangles(int level) {
  const double g = 0.5 * (1.0 + std::sqrt(5.0));
  const double b = 1.0 / std::sqrt(1.0 + g * g);
  const double a = b * g;
  const std::array<Vec3, 12> v = {Vec3(a, -b, 0), Vec3(a, b, 0),   Vec3(-a, b, 0),
                                  Vec3(-a, -b, 0), Vec3(0, a, -b), Vec3(0, a, b),
                                  Vec3(0, -a, b),  Vec3(0, -a, -b), Vec3(-b, 0, a),
                                  Vec3(b, 0, a),   Vec3(b, 0, -a), Vec3(-b, 0, -a)};
  static constexpr int kFaces[20][3] = {
      {1, 0, 10}, {0, 1, 9},  {0, 9, 6},  {9, 8, 6},   {0, 7, 10}, {6, 7, 0},  {7, 6, 3},
      {6, 8, 3},  {11, 10, 7}, {7, 3, 11}, {3, 2, 11}, {2, 3, 8},  {10, 11, 4}, {2, 4, 11},
      {5, 4, 2},  {2, 8, 5},  {4, 1, 10}, {4, 5, 1},  {5, 9, 1},  {8, 9, 5}};
  std::vector<std::array<Vec3, 3>> triangles;
  triangles.reserve(20);
  for (const auto& face : kFaces) triangles.push_back({v[face[0]], v[face[1]], v[face[2]]});
  for (int l = 0; l < level; ++l) {
    std::vector<std::array<Vec3, 3>> children;
    children.reserve(triangles.size() * 4);
    for (const auto& t : triangles) {
      const Vec3 e0 = (t[1] + t[2]).normalized();
      const Vec3 e1 = (t[2] + t[0]).normalized();
      const Vec3 e2 = (t[0] + t[1]).normalized();
      children.push_back({t[0], e2, e1});
      children.push_back({e2, t[1], e0});
      children.push_back({e1, e0, t[2]});
      children.push_back({e0, e1, e2});
    }
    triangles = std::move(children);
  }
  return triangles;
}

bool ReadStellariumFile(const std::string& path, int expected_level, StellariumFile* out,
                        std::string* error) {
  auto fail = [&](const std::string& message) {
    *error = path + ": " + message;
    return false;
  };
  std::ifstream in(path, std::ios::binary);
  if (!in) return fail(std::string("cannot open: ") + std::strerror(errno));
  const std::vector<unsigned char> bytes((std::istreambuf_iterator<char>(in)),
                                         std::istreambuf_iterator<char>());
  out->path = path;
  out->size_bytes = bytes.size();
  out->stars.clear();
  if (bytes.size() < kHeaderBytes) {
    return fail("file too short for the 32-byte header (" + std::to_string(bytes.size()) +
                " bytes)");
  }
  StellariumHeader& h = out->header;
  const unsigned char* p = bytes.data();
  h.magic = U32(p);
  h.type = I32(p + 4);
  h.major = I32(p + 8);
  h.minor = I32(p + 12);
  h.level = I32(p + 16);
  h.mag_min_millimag = I32(p + 20);
  h.mag_range_millimag = I32(p + 24);
  h.mag_steps = I32(p + 28);
  if (h.magic != kStellariumMagic) {
    return fail("bad magic " + Hex(h.magic) + " (expected " + Hex(kStellariumMagic) +
                "): not a Stellarium star catalog, or byte-swapped");
  }
  if (h.type != 0) {
    return fail("record type " + std::to_string(h.type) +
                " not supported (only type 0, 28-byte Hipparcos records)");
  }
  if (h.major != 0 || h.minor != 8) {
    return fail("format version " + std::to_string(h.major) + "." + std::to_string(h.minor) +
                " not supported (expected 0.8)");
  }
  if (h.level != expected_level || h.level < 0 || h.level > kMaxLevel) {
    return fail("level " + std::to_string(h.level) + " in the header, expected " +
                std::to_string(expected_level) + " (from the file name)");
  }
  if (h.mag_steps <= 0 || h.mag_range_millimag <= 0) {
    return fail("bad magnitude scale: mag_range " + std::to_string(h.mag_range_millimag) +
                ", mag_steps " + std::to_string(h.mag_steps) + " (both must be > 0)");
  }

  const std::size_t zones = 20u << (2 * h.level);
  const std::size_t counts_end = kHeaderBytes + 4 * zones;
  if (bytes.size() < counts_end) {
    return fail("file too short for the " + std::to_string(zones) + " zone counts (" +
                std::to_string(bytes.size()) + " bytes, need at least " +
                std::to_string(counts_end) + ")");
  }
  std::vector<std::uint32_t> counts(zones);
  std::uint64_t total = 0;
  for (std::size_t z = 0; z < zones; ++z) {
    counts[z] = U32(p + kHeaderBytes + 4 * z);
    total += counts[z];
  }
  const std::uint64_t expected_size = counts_end + kRecordBytes * total;
  if (bytes.size() != expected_size) {
    return fail("length " + std::to_string(bytes.size()) + " bytes does not match the header: " +
                "32 + 4 * " + std::to_string(zones) + " zones + 28 * " + std::to_string(total) +
                " stars = " + std::to_string(expected_size));
  }

  // Zone frames, and the file's position scale (see docs/catalog.md).
  const auto triangles = StellariumZoneTriangles(h.level);
  std::vector<Zone> frames(zones);
  double scale = 0.0;
  for (std::size_t z = 0; z < zones; ++z) {
    const auto& t = triangles[z];
    Zone& f = frames[z];
    f.center = (t[0] + t[1] + t[2]).normalized();
    f.axis0 = Vec3::UnitZ().cross(f.center).normalized();
    f.axis1 = f.center.cross(f.axis0);
    for (const Vec3& corner : t) {
      const double mu0 = (corner - f.center).dot(f.axis0);
      const double mu1 = (corner - f.center).dot(f.axis1);
      const double f_inv = 1.0 / std::sqrt(1.0 - mu0 * mu0 - mu1 * mu1);
      scale = std::max({scale, std::fabs(mu0) * f_inv, std::fabs(mu1) * f_inv});
    }
  }
  scale /= 2147483647.0;

  constexpr double kTenthMasToRad = 1e-4 * kArcsecToRad;
  out->stars.reserve(static_cast<std::size_t>(total));
  const unsigned char* record = p + counts_end;
  for (std::size_t z = 0; z < zones; ++z) {
    const Zone& f = frames[z];
    for (std::uint32_t k = 0; k < counts[z]; ++k, record += kRecordBytes) {
      StellariumStar star;
      star.hip = static_cast<std::uint32_t>(record[0]) |
                 (static_cast<std::uint32_t>(record[1]) << 8) |
                 (static_cast<std::uint32_t>(record[2]) << 16);
      star.component = record[3];
      const double x0 = I32(record + 4);
      const double x1 = I32(record + 8);
      star.b_v = record[12] * (4.0 / 127.0) - 0.5;
      star.v_millimag = h.mag_min_millimag + record[13] * h.mag_range_millimag / h.mag_steps;
      const double dx0 = I32(record + 16);
      const double dx1 = I32(record + 20);
      star.parallax_mas = I32(record + 24) * 0.01;
      star.zone = static_cast<std::uint32_t>(z);
      star.unit_icrs = (f.center + scale * x0 * f.axis0 + scale * x1 * f.axis1).normalized();

      const Vec3& u = star.unit_icrs;
      const double rho = std::hypot(u.x(), u.y());
      const Vec3 east = rho > 0.0 ? Vec3(-u.y() / rho, u.x() / rho, 0.0) : Vec3::UnitY();
      const Vec3 north = u.cross(east);
      const Vec3 motion = (dx0 * f.axis0 + dx1 * f.axis1) * kTenthMasToRad;  // rad/yr
      star.approx_pm_ra_cosdec_mas_per_yr = motion.dot(east) * kRadToArcsec * 1e3;
      star.approx_pm_dec_mas_per_yr = motion.dot(north) * kRadToArcsec * 1e3;
      out->stars.push_back(star);
    }
  }
  return true;
}

bool ReadProperMotionTable(const std::string& path,
                           std::unordered_map<std::uint32_t, ProperMotion>* out,
                           std::string* error) {
  std::ifstream in(path);
  if (!in) {
    *error = path + ": cannot open: " + std::strerror(errno);
    return false;
  }
  out->clear();
  std::string line;
  int line_number = 0;
  while (std::getline(in, line)) {
    ++line_number;
    const std::size_t first = line.find_first_not_of(" \t\r");
    if (first == std::string::npos || line[first] == '#') continue;
    std::istringstream fields(line);
    std::string hip_text, ra_text, dec_text, extra;
    fields >> hip_text >> ra_text >> dec_text;
    const std::string where = path + ":" + std::to_string(line_number) + ": ";
    if (dec_text.empty() || (fields >> extra)) {
      *error = where + "expected 3 fields (HIP mu_alpha* mu_delta), got \"" + line + "\"";
      return false;
    }
    std::uint32_t hip = 0;
    const auto hip_result = std::from_chars(hip_text.data(), hip_text.data() + hip_text.size(), hip);
    if (hip_result.ec != std::errc() || hip_result.ptr != hip_text.data() + hip_text.size() ||
        hip == 0) {
      *error = where + "HIP: not a positive integer: \"" + hip_text + "\"";
      return false;
    }
    ProperMotion pm;
    const std::string* texts[2] = {&ra_text, &dec_text};
    double* values[2] = {&pm.pm_ra_cosdec_mas_per_yr, &pm.pm_dec_mas_per_yr};
    const char* names[2] = {"mu_alpha*", "mu_delta"};
    for (int i = 0; i < 2; ++i) {
      const std::string& t = *texts[i];
      const auto r = std::from_chars(t.data(), t.data() + t.size(), *values[i]);
      if (r.ec != std::errc() || r.ptr != t.data() + t.size() || !std::isfinite(*values[i])) {
        *error = where + names[i] + ": not a number: \"" + t + "\"";
        return false;
      }
    }
    if (!out->emplace(hip, pm).second) {
      *error = where + "HIP " + hip_text + " appears twice";
      return false;
    }
  }
  if (out->empty()) {
    *error = path + ": no proper motions found";
    return false;
  }
  return true;
}

}  // namespace astrodeck::tools
