#include "astrodeck/io/calibration_file.hpp"

#include "astrodeck/core/format.hpp"
#include <cstdio>
#include <sstream>

#include "astrodeck/io/atomic_file.hpp"
#include "yaml_reader.hpp"

namespace astrodeck::io {
namespace {

using detail::MapReader;
using detail::YamlContext;

void ReadTriple(MapReader map, AngleTripleArcsec* out) {
  map.Read("azimuth", &out->azimuth, true);
  map.Read("elevation", &out->elevation, true);
  map.Read("roll", &out->roll, true);
  map.Finish();
}

bool ReadUtc(MapReader& map, const char* key, UtcTime* out) {
  std::string text;
  if (!map.Read(key, &text, true)) return false;
  const UtcParseResult parsed = ParseIso8601Utc(text);
  if (parsed.status == TimeStatus::kInvalid) {
    map.context()->AddError(map.MarkOf(key), map.PathOf(key), text, "not a UTC instant",
                            "ISO 8601, e.g. 2013-03-15T13:00:00.000Z");
    return false;
  }
  *out = parsed.utc;
  return true;
}

bool ReadMatrix(MapReader& root, const char* key, Mat3* out) {
  const YAML::Node rows = root.Sequence(key, true);
  if (!rows.IsDefined()) return false;
  bool ok = rows.size() == 3;
  for (std::size_t r = 0; ok && r < 3; ++r) {
    ok = rows[r].IsSequence() && rows[r].size() == 3;
    for (std::size_t c = 0; ok && c < 3; ++c) {
      try {
        (*out)(static_cast<int>(r), static_cast<int>(c)) = rows[r][c].as<double>();
      } catch (const YAML::Exception&) {
        ok = false;
      }
    }
  }
  if (!ok) {
    root.context()->AddError(rows.Mark(), root.PathOf(key), "", "not a 3 x 3 matrix", "3 rows of 3 numbers");
  }
  return ok;
}

void ReadCalibration(MapReader root, InstallationCalibration* out) {
  std::string text;
  if (root.Read("sensor", &text, true) && !ParseSensorId(text, &out->sensor)) {
    root.context()->AddError(root.MarkOf("sensor"), "sensor", text, "unknown sensor id", kSensorIdAllowed);
  }
  double degrees = 0.0;
  if (root.Read("azimuth_deg", &degrees, true)) out->angles.azimuth_rad = degrees * kDegToRad;
  if (root.Read("elevation_deg", &degrees, true)) out->angles.elevation_rad = degrees * kDegToRad;
  if (root.Read("roll_deg", &degrees, true)) out->angles.roll_rad = degrees * kDegToRad;
  ReadTriple(root.Map("std_arcsec", true), &out->std_arcsec);
  ReadTriple(root.Map("sigma_arcsec", true), &out->sigma_arcsec);
  root.Read("frames_used", &out->frames_used, true);
  root.Read("frames_rejected", &out->frames_rejected, true);
  root.Read("stars_used", &out->stars_used, true);
  // Files written before the two-level calibration have none: 0 means unknown.
  if (root.Has("effective_frames")) ReadTriple(root.Map("effective_frames", true), &out->effective_frames);
  const bool have_matrix = ReadMatrix(root, "matrix", &out->R_deck_from_sensor);
  if (root.Has("covariance_sensor_rad2")) ReadMatrix(root, "covariance_sensor_rad2", &out->covariance_sensor);
  MapReader reference = root.Map("reference_attitude", true);
  if (reference.Read("heading_deg", &degrees, true)) out->reference_attitude.heading_rad = degrees * kDegToRad;
  if (reference.Read("pitch_deg", &degrees, true)) out->reference_attitude.pitch_rad = degrees * kDegToRad;
  if (reference.Read("roll_deg", &degrees, true)) out->reference_attitude.roll_rad = degrees * kDegToRad;
  // Files written before fusion have none: 0, not given.
  reference.Read("sigma_heading_arcsec", &out->reference_sigma_heading_arcsec, false);
  reference.Read("sigma_level_arcsec", &out->reference_sigma_level_arcsec, false);
  reference.Finish();
  if (root.Read("refraction_model", &text, true) && !ParseRefractionModel(text, &out->refraction_model)) {
    root.context()->AddError(root.MarkOf("refraction_model"), "refraction_model", text, "unknown refraction model",
                             kRefractionModelAllowed);
  }
  MapReader span = root.Map("time_span", true);
  ReadUtc(span, "first_utc", &out->first_utc);
  ReadUtc(span, "last_utc", &out->last_utc);
  span.Finish();
  root.Read("format", &text, false);
  root.Finish();
  if (have_matrix) {
    const std::string problem = out->Check();
    if (!problem.empty()) root.context()->AddError(root.MarkOf("matrix"), "matrix", "", problem, "");
  }
}

Loaded<InstallationCalibration> Load(const std::string& name, const std::string* text) {
  YamlContext context(name);
  Loaded<InstallationCalibration> result;
  YAML::Node root;
  if (detail::LoadDocument(&context, text, &root)) ReadCalibration(MapReader(&context, root, ""), &result.value);
  result.errors = context.TakeErrors();
  return result;
}

}  // namespace

std::string FormatCalibrationYaml(const InstallationCalibration& c) {
  std::ostringstream out;
  auto triple = [](const AngleTripleArcsec& t) {
    return "{azimuth: " + FormatSignificant(t.azimuth, 6) + ", elevation: " + FormatSignificant(t.elevation, 6) + ", roll: " +
           FormatSignificant(t.roll, 6) + "}";
  };
  out << "# astrodeck installation calibration (docs/calibration.md). matrix is R_deck_from_sensor,\n"
      << "# v_deck = matrix * w_sensor; the angles restate it: R = Ry(azimuth) Rz(-elevation) Rx(-roll).\n";
  out << "format: astrodeck-calibration-1\n";
  out << "sensor: " << SensorIdName(c.sensor) << "\n";
  out << "azimuth_deg: " << FormatSignificant(c.angles.azimuth_rad * kRadToDeg, 14) << "\n";
  out << "elevation_deg: " << FormatSignificant(c.angles.elevation_rad * kRadToDeg, 14) << "\n";
  out << "roll_deg: " << FormatSignificant(c.angles.roll_rad * kRadToDeg, 14) << "\n";
  out << "std_arcsec: " << triple(c.std_arcsec) << "   # per-frame scatter\n";
  out << "sigma_arcsec: " << triple(c.sigma_arcsec) << "   # 1-sigma uncertainty of the estimate\n";
  out << "frames_used: " << c.frames_used << "\n";
  out << "frames_rejected: " << c.frames_rejected << "\n";
  out << "stars_used: " << c.stars_used << "\n";
  out << "effective_frames: " << triple(c.effective_frames)
      << "   # independent frames the session is worth (frame errors correlated in time count once)\n";
  out << "matrix:\n";
  for (int r = 0; r < 3; ++r) {
    out << "  - [" << FormatSignificant(c.R_deck_from_sensor(r, 0), 17) << ", " << FormatSignificant(c.R_deck_from_sensor(r, 1), 17) << ", "
        << FormatSignificant(c.R_deck_from_sensor(r, 2), 17) << "]\n";
  }
  out << "covariance_sensor_rad2:   # of the small rotation d, R_true = R_est (I + [d]x), sensor axes\n";
  for (int r = 0; r < 3; ++r) {
    out << "  - [" << FormatSignificant(c.covariance_sensor(r, 0), 10) << ", " << FormatSignificant(c.covariance_sensor(r, 1), 10) << ", "
        << FormatSignificant(c.covariance_sensor(r, 2), 10) << "]\n";
  }
  out << "reference_attitude: {heading_deg: " << FormatSignificant(c.reference_attitude.heading_rad * kRadToDeg, 14)
      << ", pitch_deg: " << FormatSignificant(c.reference_attitude.pitch_rad * kRadToDeg, 14)
      << ", roll_deg: " << FormatSignificant(c.reference_attitude.roll_rad * kRadToDeg, 14)
      << ", sigma_heading_arcsec: " << FormatSignificant(c.reference_sigma_heading_arcsec, 6)
      << ", sigma_level_arcsec: " << FormatSignificant(c.reference_sigma_level_arcsec, 6)
      << "}   # the dock reference and its 1 sigma (0: not given)\n";
  out << "refraction_model: " << RefractionModelName(c.refraction_model) << "\n";
  out << "time_span: {first_utc: " << FormatIso8601Utc(c.first_utc, 3) << ", last_utc: " << FormatIso8601Utc(c.last_utc, 3)
      << "}\n";
  return out.str();
}

bool WriteCalibrationFile(const std::string& path, const InstallationCalibration& calibration, std::string* error) {
  const std::string problem = calibration.Check();
  if (!problem.empty()) {
    *error = path + ": refusing to write an inconsistent calibration: " + problem;
    return false;
  }
  AtomicWriteOptions options;
  options.keep_backup = true;
  return WriteFileAtomic(path, FormatCalibrationYaml(calibration), error, options);
}

Loaded<InstallationCalibration> ReadCalibrationFile(const std::string& path) { return Load(path, nullptr); }
Loaded<InstallationCalibration> ParseCalibrationYaml(const std::string& yaml_text, const std::string& name) {
  return Load(name, &yaml_text);
}

}  // namespace astrodeck::io
