// The simulator's truth file (YAML), one per run. ONLY tests and benchmarks read it: the
// estimator never does. Target astrodeck::sim_truth, linked by the simulator, tests and
// benchmarks only.
#pragma once

#include <string>
#include <vector>

#include "astrodeck/core/config.hpp"
#include "astrodeck/core/frames.hpp"
#include "astrodeck/core/time.hpp"
#include "astrodeck/io/config_loader.hpp"
#include "astrodeck/io/frame_folder.hpp"

namespace astrodeck::io {

struct TruthStarRecord {
  std::uint32_t hip = 0;
  double col_px = 0.0;  // mid-exposure, seeing included
  double row_px = 0.0;
  double v_mag = 0.0;
};

struct TruthFrameRecord {
  int index = 0;
  std::string file;
  UtcTime utc;
  ReferenceAttitudeDeg ship_attitude;  // true heading, pitch, roll at mid-exposure
  SiteConfig position;
  // The mount-motion rotation m of the frame, sensor axes (roll, cross Y, cross Z), arcsec:
  // the sensor's actual attitude is R_dp_from_deck R_deck_from_sensor exp([m]x).
  Vec3 mount_offset_arcsec = Vec3::Zero();
  // The deck-flexure rotation f, deck axes (bow, up, starboard), arcsec: with it the actual
  // attitude is R_dp_from_deck exp([f]x) R_deck_from_sensor exp([m]x).
  Vec3 flexure_arcsec = Vec3::Zero();
  // The camera's stamp minus the true mid-exposure (timestamp jitter), s; and the focal
  // length the frame was rendered with (drift), mm (0 in files written before it).
  double stamp_error_s = 0.0;
  double focal_length_mm = 0.0;
  bool clouded = false;
  int false_objects = 0;
  std::vector<TruthStarRecord> stars;
};

struct TruthSensorRecord {
  SensorId sensor = SensorId::kA1;
  std::string folder;  // relative to the run directory
  InstallationAnglesDeg true_installation;
  Mat3 R_deck_from_sensor = Mat3::Identity();
  std::vector<TruthFrameRecord> frames;
};

struct TruthRun {
  std::string scenario;
  bool dock = true;
  std::string truth_refraction_model;
  std::vector<TruthSensorRecord> sensors;
};

// The sensor's actual attitude R_dp_from_sensor at a frame's mid-exposure (mount motion
// included): what a per-frame estimate is compared with.
Mat3 ActualDpFromSensor(const TruthSensorRecord& sensor, const TruthFrameRecord& frame);

std::string FormatTruthYaml(const TruthRun& run);
bool WriteTruthFile(const std::string& path, const TruthRun& run, std::string* error);
Loaded<TruthRun> ReadTruthFile(const std::string& path);

}  // namespace astrodeck::io
