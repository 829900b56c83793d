#include "kstars_stars.hpp"

#include <cerrno>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <sstream>

#include "astrodeck/core/hash.hpp"

namespace astrodeck::tools {
namespace {

std::string ReadWholeFile(const std::string& path, bool* ok) {
  std::ifstream in(path, std::ios::binary);
  if (!in) {
    *ok = false;
    return std::string("cannot open: ") + std::strerror(errno);
  }
  std::ostringstream bytes;
  bytes << in.rdbuf();
  *ok = static_cast<bool>(in) || in.eof();
  return *ok ? bytes.str() : std::string("read error");
}

// Digits only, at [begin, begin + count) of `s`; returns -1 when not all digits.
int Digits(const std::string& s, std::size_t begin, std::size_t count) {
  int value = 0;
  for (std::size_t i = begin; i < begin + count; ++i) {
    if (s[i] < '0' || s[i] > '9') return -1;
    value = value * 10 + (s[i] - '0');
  }
  return value;
}

// A fixed-width decimal number (optional sign, digits, '.', digits) at [begin, begin + count).
bool Number(const std::string& s, std::size_t begin, std::size_t count, double* value) {
  const char* first = s.data() + begin;
  const char* last = first + count;
  while (first < last && *first == ' ') ++first;
  if (first < last && *first == '+') ++first;
  const auto r = std::from_chars(first, last, *value);
  return r.ec == std::errc() && r.ptr == last && std::isfinite(*value);
}

std::uint16_t U16(const unsigned char* p) {
  return static_cast<std::uint16_t>(p[0] | (p[1] << 8));
}
std::int16_t I16(const unsigned char* p) {
  const std::uint16_t u = U16(p);
  std::int16_t value;
  std::memcpy(&value, &u, sizeof(value));
  return value;
}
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

struct ExpectedField {
  const char* name;
  int size;
  int type;  // 0 char, 3 int16, 5 int32, 7 char array
  std::int32_t scale;
};
// The layout this reader decodes (kstars-data 3.6.2). The scale of the char fields is not
// used by KStars and differs between them (unused: 100), so it is not checked.
constexpr ExpectedField kFields[] = {
    {"RA", 4, 5, 1000000},   {"Dec", 4, 5, 100000}, {"dRA", 4, 5, 10},   {"dDec", 4, 5, 10},
    {"parallax", 4, 5, 10},  {"HD", 4, 5, 10},      {"mag", 2, 3, 100},  {"bv_index", 2, 3, 100},
    {"spec_type", 2, 7, -1}, {"flags", 1, 0, -1},   {"unused", 1, 0, -1}};
constexpr std::size_t kFieldCount = sizeof(kFields) / sizeof(kFields[0]);
constexpr std::size_t kDescriptionBytes = 124;
constexpr std::size_t kFieldBytes = 16;
constexpr std::size_t kIndexEntryBytes = 12;
constexpr std::size_t kRecordBytes = 32;

}  // namespace

bool ParseKStarsTextLine(const std::string& line, KStarsTextStar* star, std::string* error) {
  if (line.size() < 56) {
    *error = "line too short (" + std::to_string(line.size()) + " characters, need 56)";
    return false;
  }
  if (line[9] != ' ' || line[19] != ' ' || line[45] != ' ') {
    *error = "expected blanks in columns 10, 20 and 46 (1-based)";
    return false;
  }
  const int ra_h = Digits(line, 0, 2);
  const int ra_m = Digits(line, 2, 2);
  double ra_s = 0.0;
  // Seconds may read 60.00 (59.995 rounded up without the carry: 12 lines); that is exact.
  if (ra_h < 0 || ra_m < 0 || line[6] != '.' || !Number(line, 4, 5, &ra_s) || ra_h > 23 ||
      ra_m > 59 || !(ra_s >= 0.0 && ra_s <= 60.0)) {
    *error = "RA: not hhmmss.ss in [0, 24 h): \"" + line.substr(0, 9) + "\"";
    return false;
  }
  const char sign = line[10];
  const int dec_d = Digits(line, 11, 2);
  const int dec_m = Digits(line, 13, 2);
  double dec_s = 0.0;
  if ((sign != '+' && sign != '-') || dec_d < 0 || dec_m < 0 || line[17] != '.' ||
      !Number(line, 15, 4, &dec_s) || dec_m > 59 || !(dec_s >= 0.0 && dec_s < 60.0)) {
    *error = "Dec: not sddmmss.s: \"" + line.substr(10, 9) + "\"";
    return false;
  }
  const double dec_abs = dec_d + dec_m / 60.0 + dec_s / 3600.0;
  if (dec_abs > 90.0) {
    *error = "Dec: beyond 90 deg: \"" + line.substr(10, 9) + "\"";
    return false;
  }
  struct Column {
    std::size_t begin, count;
    const char* name;
    double* value;
  };
  const Column columns[] = {{20, 9, "mu_alpha*", &star->pm_ra_cosdec_mas_per_yr},
                            {29, 9, "mu_delta", &star->pm_dec_mas_per_yr},
                            {38, 7, "parallax", &star->parallax_mas},
                            {46, 5, "V", &star->v_mag}};
  for (const Column& c : columns) {
    if (!Number(line, c.begin, c.count, c.value)) {
      *error = std::string(c.name) + ": not a number: \"" + line.substr(c.begin, c.count) + "\"";
      return false;
    }
  }
  star->ra_deg = 15.0 * (ra_h + ra_m / 60.0 + ra_s / 3600.0);
  if (star->ra_deg >= 360.0) star->ra_deg -= 360.0;
  star->dec_deg = sign == '-' ? -dec_abs : dec_abs;
  star->dec_seconds_rolled = line.compare(15, 4, "00.0") == 0;
  return true;
}

bool ReadKStarsTextFile(const std::string& path, KStarsTextFile* out, std::string* error) {
  bool ok = false;
  const std::string text = ReadWholeFile(path, &ok);
  if (!ok) {
    *error = path + ": " + text;
    return false;
  }
  out->path = path;
  out->size_bytes = text.size();
  out->fnv1a64 = astrodeck::Fnv1a64::Of(text);
  out->stars.clear();
  out->rolled_declinations = 0;
  std::istringstream in(text);
  std::string line;
  int line_number = 0;
  while (std::getline(in, line)) {
    ++line_number;
    if (!line.empty() && line.back() == '\r') line.pop_back();
    if (line.empty() || line[0] == '#') continue;
    KStarsTextStar star;
    std::string why;
    if (!ParseKStarsTextLine(line, &star, &why)) {
      *error = path + ":" + std::to_string(line_number) + ": " + why;
      return false;
    }
    star.line = line_number;
    if (star.dec_seconds_rolled) ++out->rolled_declinations;
    out->stars.push_back(star);
  }
  if (out->stars.empty()) {
    *error = path + ": no stars found";
    return false;
  }
  return true;
}

bool ReadKStarsBinaryFile(const std::string& path, KStarsBinaryFile* out, std::string* error) {
  auto fail = [&](const std::string& message) {
    *error = path + ": " + message;
    return false;
  };
  bool ok = false;
  const std::string data = ReadWholeFile(path, &ok);
  if (!ok) return fail(data);
  out->path = path;
  out->size_bytes = data.size();
  out->fnv1a64 = astrodeck::Fnv1a64::Of(data);
  out->stars.clear();
  const auto* p = reinterpret_cast<const unsigned char*>(data.data());
  const std::size_t size = data.size();
  const std::size_t fields_begin = kDescriptionBytes + 5;
  if (size < fields_begin + kFieldCount * kFieldBytes + 4) {
    return fail("file too short for the header (" + std::to_string(size) + " bytes)");
  }
  const std::uint16_t mark = U16(p + kDescriptionBytes);
  if (mark != 0x4b53) {
    char hex[8];
    std::snprintf(hex, sizeof(hex), "0x%04x", mark);
    return fail(std::string("byte-order mark ") + hex + " (expected 0x4b53)" +
                (mark == 0x534b ? ": big-endian file, not supported" : ": not a KStars star file"));
  }
  if (p[kDescriptionBytes + 2] != 1) {
    return fail("format version " + std::to_string(p[kDescriptionBytes + 2]) +
                " not supported (expected 1)");
  }
  const std::uint16_t field_count = U16(p + kDescriptionBytes + 3);
  if (field_count != kFieldCount) {
    return fail(std::to_string(field_count) + " fields, expected " + std::to_string(kFieldCount) +
                " (RA, Dec, dRA, dDec, parallax, HD, mag, bv_index, spec_type, flags, unused)");
  }
  for (std::size_t i = 0; i < kFieldCount; ++i) {
    const unsigned char* f = p + fields_begin + i * kFieldBytes;
    const std::string name(reinterpret_cast<const char*>(f),
                           strnlen(reinterpret_cast<const char*>(f), 10));
    const int field_size = static_cast<std::int8_t>(f[10]);
    const int type = f[11];
    const std::int32_t scale = I32(f + 12);
    const ExpectedField& e = kFields[i];
    if (name != e.name || field_size != e.size || type != e.type ||
        (e.scale >= 0 && scale != e.scale)) {
      return fail("field " + std::to_string(i + 1) + " is \"" + name + "\" (size " +
                  std::to_string(field_size) + ", type " + std::to_string(type) + ", scale " +
                  std::to_string(scale) + "), expected \"" + e.name + "\" (size " +
                  std::to_string(e.size) + ", type " + std::to_string(e.type) +
                  (e.scale >= 0 ? ", scale " + std::to_string(e.scale) : std::string()) + ")");
    }
  }
  const std::size_t index_begin = fields_begin + kFieldCount * kFieldBytes;
  const std::uint32_t entries = U32(p + index_begin);
  const std::size_t trailer =
      index_begin + 4 + static_cast<std::size_t>(entries) * kIndexEntryBytes;
  if (entries == 0 || trailer + 5 > size) {
    return fail("index of " + std::to_string(entries) + " trixels does not fit in " +
                std::to_string(size) + " bytes");
  }
  out->faint_v_mag = I16(p + trailer) / 100.0;
  out->htm_level = static_cast<std::int8_t>(p[trailer + 2]);
  if (out->htm_level < 0 || out->htm_level > 10 ||
      entries != (8u << (2 * static_cast<unsigned>(out->htm_level)))) {
    return fail("index has " + std::to_string(entries) + " trixels, HTM level " +
                std::to_string(out->htm_level) + " needs 8 * 4^level");
  }
  std::size_t next = trailer + 5;  // the first record
  for (std::uint32_t i = 0; i < entries; ++i) {
    const unsigned char* e = p + index_begin + 4 + i * kIndexEntryBytes;
    const std::uint32_t id = U32(e);
    const std::uint32_t offset = U32(e + 4);
    const std::uint32_t count = U32(e + 8);
    if (id != i || offset != next) {
      return fail("index entry " + std::to_string(i) + ": trixel " + std::to_string(id) +
                  " at offset " + std::to_string(offset) + ", expected trixel " +
                  std::to_string(i) + " at offset " + std::to_string(next));
    }
    next += static_cast<std::size_t>(count) * kRecordBytes;
    if (next > size) {
      return fail("trixel " + std::to_string(i) + " runs past the end of the file (" +
                  std::to_string(size) + " bytes)");
    }
  }
  if (next != size) {
    return fail("records end at byte " + std::to_string(next) + " but the file has " +
                std::to_string(size) + " bytes");
  }
  const std::size_t records = (size - (trailer + 5)) / kRecordBytes;
  out->stars.reserve(records);
  for (std::size_t r = 0; r < records; ++r) {
    const unsigned char* q = p + trailer + 5 + r * kRecordBytes;
    KStarsBinaryStar s;
    s.ra_deg = I32(q) * 15e-6;
    s.dec_deg = I32(q + 4) * 1e-5;
    s.pm_ra_cosdec_mas_per_yr = I32(q + 8) * 0.1;
    s.pm_dec_mas_per_yr = I32(q + 12) * 0.1;
    s.parallax_mas = I32(q + 16) * 0.1;
    s.hd = static_cast<std::uint32_t>(I32(q + 20));
    s.v_mag = I16(q + 24) / 100.0;
    if (!(s.ra_deg >= 0.0 && s.ra_deg < 360.0) || std::fabs(s.dec_deg) > 90.0) {
      return fail("record " + std::to_string(r) + ": position out of range (RA " +
                  std::to_string(s.ra_deg) + " deg, Dec " + std::to_string(s.dec_deg) + " deg)");
    }
    out->stars.push_back(s);
  }
  return true;
}

}  // namespace astrodeck::tools
