// astrodeck geometry --sensor FILE [--heading DEG --pitch DEG --roll DEG]: the camera model
// and the design installation in words and numbers, for checking a config by eye.
#include <cstdio>

#include "astrodeck/core/camera.hpp"
#include "astrodeck/core/frames.hpp"
#include "astrodeck/io/config_loader.hpp"
#include "commands.hpp"

namespace astrodeck::cli {
namespace {

const std::vector<OptionSpec> kOptions = {
    {"sensor", "FILE", "sensor config (config/sensors/a1.yaml)"},
    {"heading", "DEG", "ship true heading [0, 360), default 0"},
    {"pitch", "DEG", "ship pitch, bow up positive [-90, 90], default 0"},
    {"roll", "DEG", "ship roll, starboard down positive [-180, 180], default 0"},
};

void PrintMatrix(const char* name, const Mat3& R) {
  std::printf("  %s =\n", name);
  for (int row = 0; row < 3; ++row) {
    std::printf("    [% .9f % .9f % .9f]\n", R(row, 0), R(row, 1), R(row, 2));
  }
}

void PrintDirection(const char* what, const char* frame, const Vec3& v) {
  const AzimuthElevation az_el = AzElFromVector(v);
  std::printf("  %-22s %s [% .6f % .6f % .6f]  azimuth %10.6f deg, elevation %+10.6f deg\n", what,
              frame, v.x(), v.y(), v.z(), az_el.azimuth_rad * kRadToDeg,
              az_el.elevation_rad * kRadToDeg);
}

}  // namespace

int RunGeometry(const std::vector<std::string>& argv) {
  const ParsedArgs args("geometry", kOptions, argv);
  if (args.help()) {
    std::printf("usage: astrodeck geometry --sensor FILE [--heading DEG] [--pitch DEG] [--roll DEG]\n\n%s",
                FormatOptions(kOptions).c_str());
    return 0;
  }
  const std::string path = args.Required("sensor");
  ShipAttitudeAngles ship;
  ship.heading_rad = args.Number("heading", 0.0, 360.0, "deg").value_or(0.0) * kDegToRad;
  ship.pitch_rad = args.Number("pitch", -90.0, 90.0, "deg").value_or(0.0) * kDegToRad;
  ship.roll_rad = args.Number("roll", -180.0, 180.0, "deg").value_or(0.0) * kDegToRad;

  const io::Loaded<SensorConfig> loaded = io::LoadSensorConfig(path);
  if (!loaded.ok()) {
    std::fputs(loaded.ErrorText().c_str(), stderr);
    return 1;
  }
  const SensorConfig& sensor = loaded.value;
  const PinholeCamera camera(sensor.camera);
  const CameraConfig& c = sensor.camera;
  std::printf("sensor %s (%s), %s\n", SensorIdName(sensor.id), sensor.name.c_str(), path.c_str());
  std::printf("  camera: f = %.3f mm, pixel pitch %.4f mm, %d x %d px, principal point (col %.3f, row %.3f)\n",
              c.focal_length_mm, c.pixel_pitch_mm, c.width_px, c.height_px,
              c.principal_point_col_px, c.principal_point_row_px);
  std::printf("  field of view %.4f x %.4f deg (diagonal %.4f deg), plate scale %.3f arcsec/px\n",
              camera.FieldOfViewWidthRad() * kRadToDeg, camera.FieldOfViewHeightRad() * kRadToDeg,
              camera.FieldOfViewDiagonalRad() * kRadToDeg, camera.PlateScaleArcsecPerPx());

  const InstallationAnglesDeg& d = sensor.design_installation;
  const Mat3 R_deck_from_sensor = DeckFromSensor(InstallationAnglesFromDeg(d));
  std::printf("  design installation: azimuth %.6f deg, elevation %.6f deg, roll %.6f deg\n",
              d.azimuth_deg, d.elevation_deg, d.roll_deg);
  PrintMatrix("R_deck_from_sensor", R_deck_from_sensor);
  std::printf("  (deck: X bow, Y up, Z starboard; azimuth from the bow toward starboard)\n");
  PrintDirection("boresight", "deck", R_deck_from_sensor.col(0));
  PrintDirection("image up", "deck", R_deck_from_sensor.col(1));

  const Mat3 R_dp_from_deck = DpFromDeck(ship);
  const Mat3 R_dp_from_sensor = R_dp_from_deck * R_deck_from_sensor;
  std::printf("  ship: heading %.6f deg, pitch %.6f deg, roll %.6f deg\n",
              ship.heading_rad * kRadToDeg, ship.pitch_rad * kRadToDeg, ship.roll_rad * kRadToDeg);
  std::printf("  (DP: X north, Y up, Z east; azimuth from north toward east)\n");
  PrintDirection("bow", "DP", R_dp_from_deck.col(0));
  PrintDirection("boresight", "DP", R_dp_from_sensor.col(0));
  const SensorPointingAngles pointing = SensorPointingFromMatrix(R_dp_from_sensor);
  std::printf("  sensor attitude R_dp_from_sensor: azimuth %.6f deg, elevation %.6f deg, roll %.6f deg\n",
              pointing.azimuth_rad * kRadToDeg, pointing.elevation_rad * kRadToDeg,
              pointing.roll_rad * kRadToDeg);
  return 0;
}

}  // namespace astrodeck::cli
