#include "astrodeck/io/truth_file.hpp"

#include <sstream>

#include "astrodeck/io/atomic_file.hpp"
#include "yaml_reader.hpp"

namespace astrodeck::io {

Mat3 ActualDpFromSensor(const TruthSensorRecord& sensor, const TruthFrameRecord& frame) {
  const Mat3 R_dp_from_deck = DpFromDeck(ShipAttitudeAnglesFromDeg(frame.ship_attitude));
  return R_dp_from_deck * ExpRotation(frame.flexure_arcsec * kArcsecToRad) * sensor.R_deck_from_sensor *
         ExpRotation(frame.mount_offset_arcsec * kArcsecToRad);
}

std::string FormatTruthYaml(const TruthRun& run) {
  std::ostringstream out;
  out.precision(12);
  out << "# astrodeck simulator truth. Tests and benchmarks only: the estimator never reads this.\n";
  out << "scenario: " << run.scenario << "\n";
  out << "mode: " << (run.dock ? "dock" : "sea") << "\n";
  out << "truth_refraction_model: " << run.truth_refraction_model << "\n";
  out << "sensors:\n";
  for (const TruthSensorRecord& sensor : run.sensors) {
    const InstallationAnglesDeg& a = sensor.true_installation;
    out << "  - sensor: " << SensorIdName(sensor.sensor) << "\n";
    out << "    folder: " << sensor.folder << "\n";
    out << "    true_installation: {azimuth_deg: " << a.azimuth_deg << ", elevation_deg: " << a.elevation_deg
        << ", roll_deg: " << a.roll_deg << "}\n";
    out << "    R_deck_from_sensor:\n";
    for (int r = 0; r < 3; ++r) {
      out << "      - [" << sensor.R_deck_from_sensor(r, 0) << ", " << sensor.R_deck_from_sensor(r, 1) << ", "
          << sensor.R_deck_from_sensor(r, 2) << "]\n";
    }
    out << "    frames:\n";
    for (const TruthFrameRecord& f : sensor.frames) {
      out << "      - index: " << f.index << "\n";
      out << "        file: " << f.file << "\n";
      out << "        utc: " << FormatIso8601Utc(f.utc, 3) << "\n";
      out << "        ship_attitude: {heading_deg: " << f.ship_attitude.heading_deg
          << ", pitch_deg: " << f.ship_attitude.pitch_deg << ", roll_deg: " << f.ship_attitude.roll_deg << "}\n";
      out << "        position: {latitude_deg: " << f.position.latitude_deg << ", longitude_deg: "
          << f.position.longitude_deg << ", height_m: " << f.position.height_m << "}\n";
      out << "        mount_offset_arcsec: [" << f.mount_offset_arcsec.x() << ", " << f.mount_offset_arcsec.y() << ", "
          << f.mount_offset_arcsec.z() << "]  # roll, cross Y, cross Z (sensor axes)\n";
      out << "        flexure_arcsec: [" << f.flexure_arcsec.x() << ", " << f.flexure_arcsec.y() << ", "
          << f.flexure_arcsec.z() << "]  # bow, up, starboard (deck axes)\n";
      out << "        stamp_error_s: " << f.stamp_error_s << "  # the camera's stamp minus the true mid-exposure\n";
      out << "        focal_length_mm: " << f.focal_length_mm << "  # rendered with (focal drift)\n";
      out << "        clouded: " << (f.clouded ? "true" : "false") << "\n";
      out << "        false_objects: " << f.false_objects << "\n";
      out << "        stars:  # [hip, col_px, row_px, v_mag]\n";
      for (const TruthStarRecord& s : f.stars) {
        out << "          - [" << s.hip << ", " << s.col_px << ", " << s.row_px << ", " << s.v_mag << "]\n";
      }
    }
  }
  return out.str();
}

bool WriteTruthFile(const std::string& path, const TruthRun& run, std::string* error) {
  return WriteFileAtomic(path, FormatTruthYaml(run), error);
}

Loaded<TruthRun> ReadTruthFile(const std::string& path) {
  Loaded<TruthRun> result;
  detail::YamlContext context(path);
  YAML::Node root;
  // Truth files of long runs hold every star of every frame: far larger than a config.
  constexpr std::size_t kMaxTruthBytes = std::size_t{1} << 30;
  if (!detail::LoadDocument(&context, nullptr, &root, kMaxTruthBytes)) {
    result.errors = context.TakeErrors();
    return result;
  }
  try {
    TruthRun& run = result.value;
    run.scenario = root["scenario"].as<std::string>();
    run.dock = root["mode"].as<std::string>() == "dock";
    run.truth_refraction_model = root["truth_refraction_model"].as<std::string>();
    for (const YAML::Node& s : root["sensors"]) {
      TruthSensorRecord sensor;
      ParseSensorId(s["sensor"].as<std::string>(), &sensor.sensor);
      sensor.folder = s["folder"].as<std::string>();
      sensor.true_installation = {s["true_installation"]["azimuth_deg"].as<double>(),
                                  s["true_installation"]["elevation_deg"].as<double>(),
                                  s["true_installation"]["roll_deg"].as<double>()};
      for (int r = 0; r < 3; ++r) {
        for (int c = 0; c < 3; ++c) sensor.R_deck_from_sensor(r, c) = s["R_deck_from_sensor"][r][c].as<double>();
      }
      for (const YAML::Node& f : s["frames"]) {
        TruthFrameRecord frame;
        frame.index = f["index"].as<int>();
        frame.file = f["file"].as<std::string>();
        frame.utc = ParseIso8601Utc(f["utc"].as<std::string>()).utc;
        frame.ship_attitude = {f["ship_attitude"]["heading_deg"].as<double>(),
                               f["ship_attitude"]["pitch_deg"].as<double>(),
                               f["ship_attitude"]["roll_deg"].as<double>()};
        frame.position = {f["position"]["latitude_deg"].as<double>(), f["position"]["longitude_deg"].as<double>(),
                          f["position"]["height_m"].as<double>()};
        if (const YAML::Node e = f["stamp_error_s"]) frame.stamp_error_s = e.as<double>();
        if (const YAML::Node e = f["focal_length_mm"]) frame.focal_length_mm = e.as<double>();
        if (const YAML::Node m = f["mount_offset_arcsec"]) {
          frame.mount_offset_arcsec = Vec3(m[0].as<double>(), m[1].as<double>(), m[2].as<double>());
        }
        if (const YAML::Node m = f["flexure_arcsec"]) {
          frame.flexure_arcsec = Vec3(m[0].as<double>(), m[1].as<double>(), m[2].as<double>());
        }
        frame.clouded = f["clouded"].as<bool>();
        frame.false_objects = f["false_objects"].as<int>();
        for (const YAML::Node& star : f["stars"]) {
          frame.stars.push_back({star[0].as<std::uint32_t>(), star[1].as<double>(), star[2].as<double>(),
                                 star[3].as<double>()});
        }
        sensor.frames.push_back(std::move(frame));
      }
      run.sensors.push_back(std::move(sensor));
    }
  } catch (const YAML::Exception& e) {
    context.AddError(e.mark, "", "", std::string("malformed truth file: ") + e.what(), "");
  }
  result.errors = context.TakeErrors();
  return result;
}

}  // namespace astrodeck::io
