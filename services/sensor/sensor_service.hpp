// astrodeck-sensor: one star sensor's service. DDS in (raw images, ship position, weather,
// dock reference attitude, calibration commands), the core pipeline, DDS out (star
// observations, sensor attitude, single-sensor ship attitude, the installation calibration
// (durable), status heartbeat). docs/services.md describes topics, modes and states.
//
// Never throws out of Run(): a bad frame or input becomes a status and a last_error.
#pragma once

#include <array>
#include <atomic>
#include <chrono>
#include <cstdint>
#include <deque>
#include <memory>
#include <optional>
#include <set>
#include <string>
#include <vector>

#include "astrodeck/core/calibration.hpp"
#include "astrodeck/core/dock_calibration.hpp"
#include "astrodeck/core/pipeline.hpp"
#include "astrodeck/core/sensor_run.hpp"
#include "astrodeck/dds/participant.hpp"
#include "astrodeck/dds/reader.hpp"
#include "astrodeck/dds/topics.hpp"
#include "astrodeck/dds/writer.hpp"
#include "astrodeck/io/config_loader.hpp"
#include "astrodeck/io/earth_orientation_file.hpp"
#include "astrodeck/io/sensor_resources.hpp"

namespace astrodeck::sensor {

struct ServiceOptions {
  std::string sensor_file;       // --config
  std::string environment_file;  // --environment: site/weather defaults until live values
  std::string catalog_file;
  std::string cache_dir;
  std::string calibration_file;  // overrides service.calibration_file when not empty
  std::optional<SensorServiceMode> start_mode;  // overrides service.start_mode
  std::optional<int> calibration_frames;        // overrides service.calibration_frames
  dds::ParticipantOptions participant;
};

// Latest value of an input, with its data time.
template <typename T>
struct Latest {
  std::optional<T> value;
  std::int64_t utc_unix_ns = 0;
  bool live = false;  // from DDS (else from the configuration, or nothing)
};

class SensorService {
 public:
  // Loads configuration, catalog, database and the last calibration; creates the DDS
  // endpoints. Throws std::runtime_error with readable text (file, key) on a bad start.
  explicit SensorService(const ServiceOptions& options);
  ~SensorService();

  // Processes until `stop` becomes true.
  void Run(const std::atomic<bool>& stop);

  // For logs and tests.
  std::uint64_t frames_processed() const { return frames_processed_; }

 private:
  void PollInputs();
  void HandleCommands();
  void HandleImage(const msg::RawImage& image);
  void StartCalibration(const std::string& why);
  void FinishCalibration();
  void AbortCalibration(const std::string& why);
  // Saves `calibration` as the active one (atomically, .bak kept) and uses it; false when it
  // could not be saved (the previous one stays in use).
  bool Activate(const InstallationCalibration& calibration, const std::string& why);
  void OfferCandidate(const InstallationCalibration& calibration, double moved_arcsec);
  void AcceptCandidate(const std::string& why);
  // Forgets the pending candidate: its file and its topic instance.
  void DropCandidate();
  void LoadStoredCalibrations();
  void PublishShipAttitude(std::int64_t frame_ns, const FrameSolution& solution);
  void PublishCalibration();
  void PublishStatus(std::int64_t now_ns);
  void SetError(const std::string& error);
  // Degradation reasons for a frame at `frame_ns` (empty: inputs fresh).
  std::string InputProblems(std::int64_t frame_ns) const;
  // The Earth orientation at `frame_ns`; logs a change of its quality (aging, stale, out of
  // the file's days) and adds a degrading one to *problems.
  EarthOrientationConfig EarthOrientationAt(std::int64_t frame_ns, std::string* problems);
  std::string CalibrationPath() const;
  // The waiting candidate: calibration-a1.yaml -> calibration-a1.candidate.yaml.
  std::string CandidatePath() const;

  ServiceOptions options_;
  std::unique_ptr<io::SensorResources> resources_;
  SensorId sensor_id_ = SensorId::kA1;
  std::string partition_;  // this head's DDS partition (SensorPartition): its frames come in there
  std::uint32_t service_id_ = 0;
  SensorServiceConfig service_config_;
  io::EnvironmentConfig environment_;
  // The Earth orientation of each frame: the environment's finals2000A file, interpolated,
  // or its fixed values.
  io::EarthOrientationSource earth_orientation_;
  EarthOrientationQuality earth_orientation_logged_ = EarthOrientationQuality::kConfigured;

  dds::Participant participant_;
  dds::Reader<msg::RawImage> images_;
  dds::Reader<msg::ShipPosition> positions_;
  dds::Reader<msg::Weather> weather_reader_;
  dds::Reader<msg::ReferenceAttitude> references_;
  dds::Reader<msg::EarthOrientationSeries> earth_orientation_reader_;  // used without a file of its own
  dds::Reader<msg::CalibrationCommand> commands_;
  dds::Writer<msg::StarObservations> observations_;
  dds::Writer<msg::SensorAttitude> attitudes_;
  // The head's own ship attitude (diagnostics; consumers take the fused one). Null when DDS
  // Security grants ShipAttitude to the fusion service only.
  std::unique_ptr<dds::Writer<msg::ShipAttitude>> ship_attitudes_;
  dds::Writer<msg::InstallationCalibration> calibrations_;
  dds::Writer<msg::InstallationCalibration> candidates_;
  dds::Writer<msg::ServiceStatus> status_;

  Latest<SiteConfig> position_;
  Latest<WeatherConfig> weather_;
  Latest<DockReference> reference_;
  std::uint32_t reference_id_ = 0;  // the latest reference's topic key

  SensorRun run_;  // pipeline, tracker and fallback prior (reference attitude x installation)
  std::optional<InstallationCalibration> calibration_;  // active
  std::optional<InstallationCalibration> candidate_;    // waiting for the operator
  DockCalibration dock_;
  double raw_image_deadline_s_ = 0.0;  // from the reader's QoS profile; 0: none

  std::uint64_t frames_processed_ = 0;
  std::uint64_t frames_rejected_ = 0;
  std::uint64_t frames_ignored_ = 0;             // another sensor_id
  std::set<std::uint32_t> unknown_sensors_logged_;  // sensor_ids that are no head, logged once
  std::uint64_t deadline_missed_seen_ = 0;
  bool frames_stopped_ = false;  // the raw-image deadline was missed since the last frame
  std::string last_error_;
  std::string degraded_reason_;
  std::deque<std::chrono::steady_clock::time_point> recent_frames_;
  // The last 100 frames' stage times (ms): decode, extract, identify, attitude, total.
  std::deque<std::array<double, 5>> recent_stage_ms_;
  std::chrono::steady_clock::time_point next_status_{};
};

}  // namespace astrodeck::sensor
