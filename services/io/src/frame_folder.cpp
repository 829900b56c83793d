#include "astrodeck/io/frame_folder.hpp"

#include "astrodeck/core/format.hpp"
#include <sys/stat.h>

#include <cerrno>
#include <cstdint>
#include <cstring>
#include <map>
#include <fstream>
#include <opencv2/imgcodecs.hpp>
#include <sstream>

#include "astrodeck/core/time.hpp"
#include "astrodeck/io/atomic_file.hpp"
#include "csv_util.hpp"
#include "yaml_reader.hpp"

namespace astrodeck::io {
namespace {

using detail::LoadDocument;
using detail::MapReader;
using detail::YamlContext;
using detail::CsvError;
using detail::ParseDouble;
using detail::RegularFileSize;

constexpr const char* kCsvHeaderDock = "file,utc,exposure_s";
constexpr const char* kCsvHeaderSea = "file,utc,exposure_s,latitude_deg,longitude_deg,height_m";



void ReadSession(YamlContext* context, const YAML::Node& root, SessionInfo* out) {
  MapReader map(context, root, "");
  std::string sensor;
  if (map.Read("sensor", &sensor, true) && !ParseSensorId(sensor, &out->sensor)) {
    context->AddError(map.MarkOf("sensor"), "sensor", sensor, "unknown sensor id", kSensorIdAllowed);
  }
  MapReader site = map.Map("site", true);
  detail::ReadSite(site, &out->site, true);
  site.Finish();
  detail::ReadWeather(map.Map("weather", true), &out->weather, true);
  detail::ReadEarthOrientation(map.Map("earth_orientation", true), &out->earth_orientation, true);
  if (map.Has("reference_attitude")) {
    MapReader reference = map.Map("reference_attitude", true);
    ReferenceAttitudeDeg angles;
    reference.Read("heading_deg", &angles.heading_deg, true);
    reference.Read("pitch_deg", &angles.pitch_deg, true);
    reference.Read("roll_deg", &angles.roll_deg, true);
    reference.Read("sigma_heading_arcsec", &angles.sigma_heading_arcsec, false);
    reference.Read("sigma_level_arcsec", &angles.sigma_level_arcsec, false);
    reference.Finish();
    out->reference_attitude = angles;
  } else {
    map.Map("reference_attitude", false);  // declare the key as known
  }
  map.Finish();
  context->AddValidationIssues(out->site.Validate(), "site");
  context->AddValidationIssues(out->weather.Validate(), "weather");
  context->AddValidationIssues(out->earth_orientation.Validate(), "earth_orientation");
  if (out->reference_attitude) {
    const ReferenceAttitudeDeg& r = *out->reference_attitude;
    ConfigIssues issues;
    if (!(r.heading_deg >= 0.0 && r.heading_deg < 360.0)) issues.push_back({"heading_deg", FormatSignificant(r.heading_deg, 10), "[0, 360) deg"});
    if (!(r.pitch_deg >= -90.0 && r.pitch_deg <= 90.0)) issues.push_back({"pitch_deg", FormatSignificant(r.pitch_deg, 10), "[-90, 90] deg"});
    if (!(r.roll_deg > -180.0 && r.roll_deg <= 180.0)) issues.push_back({"roll_deg", FormatSignificant(r.roll_deg, 10), "(-180, 180] deg"});
    if (!(r.sigma_heading_arcsec >= 0.0 && r.sigma_heading_arcsec <= 3600.0)) {
      issues.push_back({"sigma_heading_arcsec", FormatSignificant(r.sigma_heading_arcsec, 10), "[0, 3600] arcsec"});
    }
    if (!(r.sigma_level_arcsec >= 0.0 && r.sigma_level_arcsec <= 3600.0)) {
      issues.push_back({"sigma_level_arcsec", FormatSignificant(r.sigma_level_arcsec, 10), "[0, 3600] arcsec"});
    }
    context->AddValidationIssues(issues, "reference_attitude");
  }
}

void ReadFramesCsv(const std::string& path, FrameFolder* folder, std::vector<ConfigError>* errors) {
  // 64 MiB is about a million frames; /dev/zero or a pipe would never end.
  constexpr std::uintmax_t kMaxCsvBytes = std::uintmax_t{64} << 20;
  std::string why;
  std::uintmax_t bytes = 0;
  if (!RegularFileSize(path, &bytes, &why)) {
    errors->push_back(CsvError(path, 0, "", "", why, "a regular file"));
    return;
  }
  if (bytes > kMaxCsvBytes) {
    errors->push_back(CsvError(path, 0, "", std::to_string(bytes) + " bytes", "file too large",
                               "at most " + std::to_string(kMaxCsvBytes) + " bytes"));
    return;
  }
  std::ifstream in(path);
  if (!in) {
    errors->push_back(CsvError(path, 0, "", "", std::string("cannot open: ") + std::strerror(errno), ""));
    return;
  }
  std::string line;
  int number = 0;
  bool at_sea = false;
  // A frame listed twice would count twice (more frames used, a sigma too small): the first
  // line of each file and each epoch is kept, a repeat is an error naming both lines.
  std::map<std::string, int> line_of_file;
  std::map<std::int64_t, int> line_of_epoch;
  while (std::getline(in, line)) {
    ++number;
    if (!line.empty() && line.back() == '\r') line.pop_back();
    if (number == 1) {
      if (line == kCsvHeaderSea) {
        at_sea = true;
      } else if (line != kCsvHeaderDock) {
        errors->push_back(CsvError(path, 1, "header", "\"" + line + "\"", "unexpected header",
                                   std::string(kCsvHeaderDock) + " or " + kCsvHeaderSea));
        return;
      }
      continue;
    }
    if (line.empty()) continue;
    const std::vector<std::string> cells = detail::SplitCsvLine(line);  // a trailing comma is a column
    const std::size_t expected = at_sea ? 6 : 3;
    if (cells.size() != expected) {
      errors->push_back(CsvError(path, number, "", std::to_string(cells.size()) + " columns",
                                 "wrong number of columns", std::to_string(expected)));
      continue;
    }
    FrameRecord frame;
    frame.line = number;
    frame.file = cells[0];
    if (frame.file.empty() || frame.file.find('/') != std::string::npos) {
      errors->push_back(CsvError(path, number, "file", "\"" + cells[0] + "\"", "not a file name in the folder", ""));
      continue;
    }
    const UtcParseResult utc = ParseIso8601Utc(cells[1]);
    if (utc.status == TimeStatus::kInvalid) {
      errors->push_back(CsvError(path, number, "utc", cells[1], "not a UTC time", "ISO 8601 like 2013-03-15T13:00:00.100Z"));
      continue;
    }
    frame.utc = utc.utc;
    // No star-tracker frame predates 1960 (ERFA's UTC) or is from beyond 2200.
    if (frame.utc.year < 1960 || frame.utc.year > 2200) {
      errors->push_back(CsvError(path, number, "utc", cells[1], "year out of range", "[1960, 2200]"));
      continue;
    }
    if (const auto [first, inserted] = line_of_file.emplace(frame.file, number); !inserted) {
      errors->push_back(CsvError(path, number, "file", "\"" + frame.file + "\"",
                                 "duplicate file (first on line " + std::to_string(first->second) + ")",
                                 "each frame once"));
      continue;
    }
    if (const auto [first, inserted] = line_of_epoch.emplace(UnixNsFromUtc(frame.utc), number); !inserted) {
      errors->push_back(CsvError(path, number, "utc", cells[1],
                                 "duplicate epoch (first on line " + std::to_string(first->second) + ")",
                                 "each exposure once"));
      continue;
    }
    if (!ParseDouble(cells[2], &frame.exposure_s) || !(frame.exposure_s > 0.0 && frame.exposure_s <= 10.0)) {
      errors->push_back(CsvError(path, number, "exposure_s", cells[2], "out of range", "(0, 10] s"));
      continue;
    }
    if (at_sea) {
      SiteConfig position;
      if (!ParseDouble(cells[3], &position.latitude_deg) || !ParseDouble(cells[4], &position.longitude_deg) ||
          !ParseDouble(cells[5], &position.height_m) || !position.Validate().empty()) {
        errors->push_back(CsvError(path, number, "latitude_deg,longitude_deg,height_m",
                                   cells[3] + "," + cells[4] + "," + cells[5], "not a valid position",
                                   "latitude [-90, 90], longitude [-180, 360], height [-500, 10000]"));
        continue;
      }
      frame.position = position;
    }
    folder->frames.push_back(frame);
  }
  if (number == 0) errors->push_back(CsvError(path, 0, "", "", "empty file", kCsvHeaderDock));
}

}  // namespace

Loaded<FrameFolder> ReadFrameFolder(const std::string& dir) {
  Loaded<FrameFolder> result;
  result.value.dir = dir;
  YamlContext context(dir + "/session.yaml");
  YAML::Node root;
  if (LoadDocument(&context, nullptr, &root)) ReadSession(&context, root, &result.value.session);
  result.errors = context.TakeErrors();
  if (!result.errors.empty()) return result;  // a bad session stops the run
  ReadFramesCsv(dir + "/frames.csv", &result.value, &result.errors);
  return result;
}

namespace {

// The PNG signature, then the IHDR chunk: length (4 bytes), "IHDR", width and height (4 bytes
// each, big-endian), bit depth, colour type (0: greyscale).
bool CheckPngHeader(const std::string& path, const ImageShape* shape, std::string* error) {
  constexpr std::uintmax_t kMaxImageBytes = std::uintmax_t{256} << 20;
  std::string why;
  std::uintmax_t bytes = 0;
  if (!RegularFileSize(path, &bytes, &why)) {
    *error = path + ": " + (why.rfind("cannot open", 0) == 0 ? std::string("missing") : why);
    return false;
  }
  if (bytes > kMaxImageBytes) {
    *error = path + ": " + std::to_string(bytes) + " bytes, more than an image may have (" +
             std::to_string(kMaxImageBytes) + ")";
    return false;
  }
  unsigned char header[26] = {};
  std::ifstream in(path, std::ios::binary);
  in.read(reinterpret_cast<char*>(header), sizeof header);
  static const unsigned char kSignature[8] = {0x89, 'P', 'N', 'G', '\r', '\n', 0x1a, '\n'};
  if (in.gcount() != sizeof header || std::memcmp(header, kSignature, 8) != 0 || std::memcmp(header + 12, "IHDR", 4) != 0) {
    *error = path + ": not a PNG image";
    return false;
  }
  const auto big_endian = [&](int at) {
    return (std::uint32_t{header[at]} << 24) | (std::uint32_t{header[at + 1]} << 16) |
           (std::uint32_t{header[at + 2]} << 8) | std::uint32_t{header[at + 3]};
  };
  const std::uint32_t width = big_endian(16), height = big_endian(20);
  const int depth = header[24], colour = header[25];
  if (colour != 0 || (depth != 8 && depth != 16)) {
    *error = path + ": not a single-channel 8- or 16-bit PNG (bit depth " + std::to_string(depth) + ", colour type " +
             std::to_string(colour) + "; refused before decoding)";
    return false;
  }
  if (shape != nullptr && (width != static_cast<std::uint32_t>(shape->width_px) ||
                           height != static_cast<std::uint32_t>(shape->height_px))) {
    *error = path + ": image is " + std::to_string(width) + " x " + std::to_string(height) + " pixels, the camera's is " +
             std::to_string(shape->width_px) + " x " + std::to_string(shape->height_px) + " (refused before decoding)";
    return false;
  }
  return true;
}

}  // namespace

FrameImage LoadFrameImage(const FrameFolder& folder, const FrameRecord& frame, const ImageShape* shape) {
  FrameImage out;
  const std::string path = folder.PathOf(frame);
  if (!CheckPngHeader(path, shape, &out.error)) return out;
  try {
    out.image = cv::imread(path, cv::IMREAD_UNCHANGED);
  } catch (const cv::Exception& e) {
    out.error = path + ": unreadable image: " + e.what();
    return out;
  }
  if (out.image.empty()) {
    struct stat info {};
    out.error = path + (::stat(path.c_str(), &info) != 0 ? ": missing" : ": unreadable or corrupt image");
    return out;
  }
  if (out.image.type() != CV_16UC1 && out.image.type() != CV_8UC1) {
    out.error = path + ": not a single-channel 8- or 16-bit image (OpenCV type " +
                std::to_string(out.image.type()) + ")";
    out.image.release();
    return out;
  }
  out.ok = true;
  return out;
}

std::string FormatSessionYaml(const SessionInfo& session) {
  std::ostringstream out;
  out.precision(12);
  out << "# astrodeck frame folder session (docs/frame-folder.md)\n";
  out << "sensor: " << SensorIdName(session.sensor) << "\n";
  out << "site: {latitude_deg: " << session.site.latitude_deg << ", longitude_deg: "
      << session.site.longitude_deg << ", height_m: " << session.site.height_m << "}\n";
  out << "weather: {temperature_c: " << session.weather.temperature_c << ", pressure_hpa: "
      << session.weather.pressure_hpa << ", relative_humidity: " << session.weather.relative_humidity << "}\n";
  out << "earth_orientation: {dut1_s: " << session.earth_orientation.dut1_s << ", xp_arcsec: "
      << session.earth_orientation.xp_arcsec << ", yp_arcsec: " << session.earth_orientation.yp_arcsec << "}\n";
  if (session.reference_attitude) {
    const ReferenceAttitudeDeg& r = *session.reference_attitude;
    out << "reference_attitude: {heading_deg: " << r.heading_deg << ", pitch_deg: " << r.pitch_deg
        << ", roll_deg: " << r.roll_deg;
    if (r.sigma_heading_arcsec > 0.0 || r.sigma_level_arcsec > 0.0) {
      out << ", sigma_heading_arcsec: " << r.sigma_heading_arcsec << ", sigma_level_arcsec: " << r.sigma_level_arcsec;
    }
    out << "}\n";
  }
  return out.str();
}

bool FrameFolderWriter::Open(const std::string& dir, const SessionInfo& session, bool at_sea,
                             std::string* error) {
  dir_ = dir;
  at_sea_ = at_sea;
  if (!MakeDirectories(dir, error)) return false;
  if (!WriteFileAtomic(dir + "/session.yaml", FormatSessionYaml(session), error)) return false;
  csv_ = std::string(at_sea ? kCsvHeaderSea : kCsvHeaderDock) + "\n";
  open_ = true;
  return true;
}

bool FrameFolderWriter::WriteFrame(const std::string& file, const UtcTime& utc, double exposure_s,
                                   const SiteConfig* position, const cv::Mat& image, std::string* error) {
  const std::string path = dir_ + "/" + file;
  bool written = false;
  try {
    written = cv::imwrite(path, image, {cv::IMWRITE_PNG_COMPRESSION, 1});
  } catch (const cv::Exception& e) {
    if (error != nullptr) *error = path + ": cannot write PNG: " + e.what();
    return false;
  }
  if (!written) {
    if (error != nullptr) *error = path + ": cannot write PNG";
    return false;
  }
  std::ostringstream line;
  line << file << "," << FormatIso8601Utc(utc, 3) << "," << FormatSignificant(exposure_s, 10);
  if (at_sea_ && position != nullptr) {
    line << "," << FormatFixed(position->latitude_deg, 10) << "," << FormatFixed(position->longitude_deg, 10) << ","
         << FormatFixed(position->height_m, 4);
  }
  csv_ += line.str() + "\n";
  return true;
}

bool FrameFolderWriter::Close(std::string* error) {
  if (!open_) return true;
  open_ = false;
  // frames.csv is written last and atomically: a folder with a frames.csv is complete.
  return WriteFileAtomic(dir_ + "/frames.csv", csv_, error);
}

FrameFolderWriter::~FrameFolderWriter() { Close(nullptr); }

}  // namespace astrodeck::io
