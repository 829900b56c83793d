// Fuzz targets for every file the tools and services read: the YAML loaders (sensor,
// environment, fusion, scenario, session.yaml, calibration file), frames.csv, rates.csv and
// the frame PNGs. The oracle: a loader never crashes or throws, refuses with a non-empty reason
// that names the file, or accepts a value that passes its own Validate()/Check().
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include <filesystem>
#include <fstream>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include "astrodeck/io/calibration_file.hpp"
#include "astrodeck/io/config_loader.hpp"
#include "astrodeck/io/frame_folder.hpp"
#include "astrodeck/io/rate_file.hpp"
#include "fuzz_driver.hpp"

namespace astrodeck::fuzz {
namespace {

// A refused input must say why, naming the file it came from.
template <typename T>
std::string Refusal(const io::Loaded<T>& loaded, const std::string& name) {
  const std::string text = loaded.ErrorText();
  if (text.empty()) return "refused without a reason";
  if (text.find(name) == std::string::npos) return "reason does not name " + name + ": " + text;
  return "";
}

std::string Issues(const ConfigIssues& issues, const char* what) {
  if (issues.empty()) return "";
  return std::string("accepted an invalid ") + what + ": " + issues.front().key + " = " + issues.front().value;
}

std::string SensorYaml(const std::string& text) {
  const auto loaded = io::ParseSensorSetup(text, "fuzz-sensor.yaml");
  if (!loaded.ok()) return Refusal(loaded, "fuzz-sensor.yaml");
  std::string problem = Issues(loaded.value.sensor.Validate(), "sensor");
  if (problem.empty()) problem = Issues(loaded.value.pipeline.Validate(), "pipeline");
  if (problem.empty()) problem = Issues(loaded.value.service.Validate(), "service");
  return problem;
}

std::string EnvironmentYaml(const std::string& text) {
  const auto loaded = io::ParseEnvironmentConfig(text, "fuzz-site.yaml");
  if (!loaded.ok()) return Refusal(loaded, "fuzz-site.yaml");
  std::string problem = Issues(loaded.value.site.Validate(), "site");
  if (problem.empty()) problem = Issues(loaded.value.weather.Validate(), "weather");
  if (problem.empty()) problem = Issues(loaded.value.earth_orientation.Validate(), "earth_orientation");
  return problem;
}

std::string FusionYaml(const std::string& text) {
  const auto loaded = io::ParseFusionConfig(text, "fuzz-fusion.yaml");
  if (!loaded.ok()) return Refusal(loaded, "fuzz-fusion.yaml");
  return Issues(loaded.value.Validate(), "fusion config");
}

// Scenarios name their sensor files relative to themselves: the seeds' ../sensors/*.yaml
// resolve against the scratch folder's copy of config/sensors.
std::string ScenarioYaml(const std::string& text) {
  const std::string path = WriteScratch("scenarios/fuzz-scenario.yaml", text);
  const auto loaded = io::LoadScenarioConfig(path);
  if (!loaded.ok()) return Refusal(loaded, "fuzz-scenario.yaml");
  return Issues(loaded.value.Validate(), "scenario");
}

std::string CalibrationYaml(const std::string& text) {
  const auto loaded = io::ParseCalibrationYaml(text, "fuzz-calibration.yaml");
  if (!loaded.ok()) return Refusal(loaded, "fuzz-calibration.yaml");
  const std::string check = loaded.value.Check();
  return check.empty() ? "" : "accepted an inconsistent calibration: " + check;
}

// A frame folder: a fixed valid frames.csv with a fuzzed session.yaml, or the other way round.
const char* const kSessionYaml =
    "sensor: A1\n"
    "site: {latitude_deg: 31.9, longitude_deg: 120.26, height_m: 5.0}\n"
    "weather: {temperature_c: 11.1, pressure_hpa: 1021.7, relative_humidity: 0.5}\n"
    "earth_orientation: {dut1_s: 0.1835, xp_arcsec: 0.04092, yp_arcsec: 0.35815}\n"
    "reference_attitude: {heading_deg: 46.474586111, pitch_deg: 0.0, roll_deg: 0.0}\n";
const char* const kFramesCsv =
    "file,utc,exposure_s\n"
    "f0001.png,2013-03-15T13:00:00.000Z,0.1\n"
    "f0002.png,2013-03-15T13:00:00.100Z,0.1\n";

std::string Folder(const std::string& session, const std::string& frames) {
  WriteScratch("folder/session.yaml", session);
  WriteScratch("folder/frames.csv", frames);
  const auto loaded = io::ReadFrameFolder(ScratchDir() + "/folder");
  if (!loaded.ok()) {
    const std::string text = loaded.ErrorText();
    if (text.empty()) return "refused without a reason";
    if (text.find("frames.csv") == std::string::npos && text.find("session.yaml") == std::string::npos) {
      return "reason names neither file: " + text;
    }
    return "";
  }
  std::string problem = Issues(loaded.value.session.site.Validate(), "session site");
  if (problem.empty()) problem = Issues(loaded.value.session.weather.Validate(), "session weather");
  std::set<std::int64_t> epochs;
  std::set<std::string> files;
  for (const io::FrameRecord& frame : loaded.value.frames) {
    if (!problem.empty()) break;
    if (frame.file.empty()) problem = "accepted a frame without a file";
    if (!(frame.exposure_s >= 0.0)) problem = "accepted exposure_s " + std::to_string(frame.exposure_s);
    if (!epochs.insert(UnixNsFromUtc(frame.utc)).second) problem = "accepted two frames at one epoch";
    if (!files.insert(frame.file).second) problem = "accepted one file twice";
  }
  return problem;
}

std::string RatesCsv(const std::string& text) {
  const std::string path = WriteScratch("rates.csv", text);
  const auto loaded = io::ReadRateFile(path);
  if (!loaded.ok()) return Refusal(loaded, "rates.csv");
  for (const AngularRateSample& rate : loaded.value) {
    if (!rate.omega_deck.allFinite() || !rate.covariance_deck.allFinite()) return "accepted a rate that is not finite";
  }
  return "";
}

// The camera of the seeds: 64 x 48 pixels.
std::string FramePng(const std::string& bytes) {
  WriteScratch("frame.png", bytes);
  io::FrameFolder folder;
  folder.dir = ScratchDir();
  io::FrameRecord record;
  record.file = "frame.png";
  const io::ImageShape shape{64, 48};
  const io::FrameImage image = io::LoadFrameImage(folder, record, &shape);
  if (!image.ok) return image.error.empty() ? "refused without a reason" : "";
  if (image.image.cols != 64 || image.image.rows != 48) return "accepted an image of another size";
  if (image.image.type() != CV_16UC1 && image.image.type() != CV_8UC1) return "accepted an image of another type";
  return "";
}

// A calibration file as the tools write it (the writer's own format, so the seed follows it).
std::vector<std::string> CalibrationSeeds() {
  InstallationCalibration c;
  c.sensor = SensorId::kA2;
  c.angles = InstallationAnglesFromDeg({274.9246, 35.1031, 0.0789});
  c.R_deck_from_sensor = DeckFromSensor(c.angles);
  c.std_arcsec = {6.1, 7.2, 55.0};
  c.sigma_arcsec = {0.4, 0.5, 3.9};
  c.covariance_sensor = Mat3::Identity() * 4e-12;
  c.frames_used = 118;
  c.frames_rejected = 2;
  c.stars_used = 2301;
  c.effective_frames = {12.0, 11.0, 30.0};
  c.reference_sigma_heading_arcsec = 1.5;
  std::string error;
  const std::string path = ScratchDir() + "/seed-calibration.yaml";
  if (!io::WriteCalibrationFile(path, c, &error)) return {};
  std::ifstream in(path);
  std::ostringstream text;
  text << in.rdbuf();
  return {text.str()};
}

// Frames of the seeds' 64 x 48 camera, 16- and 8-bit, with a star and noise.
std::vector<std::string> PngSeeds() {
  std::vector<std::string> seeds;
  for (const int type : {CV_16UC1, CV_8UC1}) {
    cv::Mat image(48, 64, type, cv::Scalar(type == CV_16UC1 ? 300 : 30));
    cv::randn(image, cv::Scalar(type == CV_16UC1 ? 300 : 30), cv::Scalar(8));
    cv::circle(image, {20, 17}, 2, cv::Scalar(type == CV_16UC1 ? 20000 : 200), cv::FILLED);
    std::vector<unsigned char> bytes;
    cv::imencode(".png", image, bytes);
    seeds.emplace_back(bytes.begin(), bytes.end());
  }
  return seeds;
}

}  // namespace
}  // namespace astrodeck::fuzz

int main(int argc, char** argv) {
  using namespace astrodeck::fuzz;
  // The scenario target's sensor files (its seeds say ../sensors/a1.yaml).
  for (const char* sensor : {"a1.yaml", "a2.yaml"}) {
    std::ifstream in(std::string(ASTRODECK_SOURCE_DIR) + "/config/sensors/" + sensor);
    std::ostringstream text;
    text << in.rdbuf();
    WriteScratch(std::string("sensors/") + sensor, text.str());
  }
  std::filesystem::create_directories(ScratchDir() + "/scenarios");
  std::filesystem::create_directories(ScratchDir() + "/folder");
  const std::vector<TargetSpec> targets = {
      {"sensor_yaml", true, SensorYaml},
      {"environment_yaml", true, EnvironmentYaml},
      {"fusion_yaml", true, FusionYaml},
      {"scenario_yaml", true, ScenarioYaml},
      {"calibration_yaml", true, CalibrationYaml, CalibrationSeeds},
      {"session_yaml", true, [](const std::string& text) { return Folder(text, kFramesCsv); }},
      {"frames_csv", true, [](const std::string& text) { return Folder(kSessionYaml, text); }},
      {"rates_csv", true, RatesCsv},
      {"frame_png", false, FramePng, PngSeeds},
  };
  return FuzzMain(argc, argv, targets);
}
