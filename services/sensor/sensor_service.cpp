#include "sensor_service.hpp"

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstring>
#include <cstdio>
#include <exception>
#include <stdexcept>

#include "astrodeck/dds/convert.hpp"
#include "astrodeck/io/calibration_file.hpp"
#include "astrodeck/io/identification_cache.hpp"

namespace astrodeck::sensor {
namespace {

constexpr std::size_t kMaxErrorLength = 256;  // ServiceStatus.last_error is string<256>

std::unique_ptr<io::SensorResources> LoadResources(const ServiceOptions& options) {
  std::string error;
  auto resources = io::LoadSensorResources(options.sensor_file, options.catalog_file, options.cache_dir, &error);
  if (!resources) throw std::runtime_error(error);
  return resources;
}

io::EnvironmentConfig LoadEnvironment(const std::string& path) {
  if (path.empty()) return {};
  io::Loaded<io::EnvironmentConfig> loaded = io::LoadEnvironmentConfig(path);
  if (!loaded.ok()) throw std::runtime_error(loaded.ErrorText());
  return loaded.value;
}

void Log(SensorId sensor, const std::string& text) {
  std::fprintf(stderr, "astrodeck-sensor %s: %s\n", SensorIdName(sensor), text.c_str());
}

DockCalibrationSettings DockSettings(const io::SensorSetup& setup, const SensorServiceConfig& service) {
  DockCalibrationSettings settings;
  settings.sensor = setup.sensor.id;
  settings.refraction_model = setup.sensor.refraction_model;
  settings.calibration = service.calibration;
  settings.target_solved_frames = service.calibration_frames;
  return settings;
}

SensorServiceConfig ServiceConfig(const io::SensorSetup& setup, const ServiceOptions& options) {
  SensorServiceConfig config = setup.service;
  if (options.start_mode) config.start_mode = *options.start_mode;
  if (options.calibration_frames) config.calibration_frames = *options.calibration_frames;
  const ConfigIssues issues = config.Validate();
  if (!issues.empty()) throw std::runtime_error(DescribeIssue(issues.front(), "service"));
  return config;
}

}  // namespace

SensorService::SensorService(const ServiceOptions& options)
    : options_(options),
      resources_(LoadResources(options)),
      sensor_id_(resources_->setup.sensor.id),
      partition_(dds::SensorPartition(SensorIdName(sensor_id_))),
      service_config_(ServiceConfig(resources_->setup, options)),
      environment_(LoadEnvironment(options.environment_file)),
      participant_(options.participant),
      // Only this head's frames: the camera publishes them in the head's partition, so
      // another head's frames are not even sent to this host.
      images_(participant_, dds::topics::kRawImage.name, dds::kRawImageDeadlineReaderProfile, partition_),
      positions_(participant_, dds::topics::kShipPosition),
      weather_reader_(participant_, dds::topics::kWeather),
      references_(participant_, dds::topics::kReferenceAttitude),
      earth_orientation_reader_(participant_, dds::topics::kEarthOrientation),
      commands_(participant_, dds::topics::kCalibrationCommand),
      // This head's outputs on its own topics ("astrodeck/A1/..."): only its identity is
      // granted them under DDS Security.
      observations_(participant_, dds::topics::kStarObservations, dds::ForHead{SensorIdName(sensor_id_)}),
      attitudes_(participant_, dds::topics::kSensorAttitude, dds::ForHead{SensorIdName(sensor_id_)}),
      calibrations_(participant_, dds::topics::kInstallationCalibration, dds::ForHead{SensorIdName(sensor_id_)}),
      candidates_(participant_, dds::topics::kCalibrationCandidate, dds::ForHead{SensorIdName(sensor_id_)}),
      status_(participant_, dds::topics::kServiceStatus),
      run_(*resources_->pipeline, DeckFromSensor(InstallationAnglesFromDeg(resources_->setup.sensor.design_installation))),
      dock_(DockSettings(resources_->setup, service_config_)),
      raw_image_deadline_s_(images_.DeadlinePeriodSeconds().value_or(0.0)) {
  service_id_ = service_config_.service_id != 0 ? service_config_.service_id : 100 + static_cast<std::uint32_t>(sensor_id_);
  if (!options.environment_file.empty()) {
    position_.value = environment_.site;
    weather_.value = environment_.weather;
  }
  try {
    ship_attitudes_ = std::make_unique<dds::Writer<msg::ShipAttitude>>(participant_, dds::topics::kShipAttitude);
  } catch (const std::exception& e) {
    if (!participant_.secure()) throw;
    Log(sensor_id_, std::string("not publishing this head's ship attitude (the fused one is fusion's): ") + e.what());
  }
  std::string eop_error;
  if (!earth_orientation_.Open(environment_.earth_orientation_file, environment_.earth_orientation,
                               environment_.earth_orientation_age, &eop_error)) {
    throw std::runtime_error(options.environment_file + ": " + eop_error);
  }
  Log(sensor_id_, "Earth orientation: " + earth_orientation_.Summary());
  LoadStoredCalibrations();
  if (service_config_.start_mode == SensorServiceMode::kCalibrate) StartCalibration("configured start_mode calibrate");
}

SensorService::~SensorService() = default;

void SensorService::LoadStoredCalibrations() {
  // The active calibration, if any: a missing file is normal before the first dock run; a
  // damaged one is reported and not used. A candidate left waiting is offered again.
  auto load = [&](const std::string& path, const char* what) -> std::optional<InstallationCalibration> {
    std::FILE* probe = std::fopen(path.c_str(), "r");
    if (probe == nullptr) return std::nullopt;
    std::fclose(probe);
    io::Loaded<InstallationCalibration> loaded = io::ReadCalibrationFile(path);
    if (!loaded.ok()) {
      SetError(std::string(what) + " not loaded: " + loaded.ErrorText());
      return std::nullopt;
    }
    if (loaded.value.sensor != sensor_id_) {
      SetError(path + ": " + what + " of sensor " + SensorIdName(loaded.value.sensor) + ", not loaded");
      return std::nullopt;
    }
    Log(sensor_id_, std::string("loaded ") + what + " " + path);
    return loaded.value;
  };
  const std::string path = CalibrationPath();
  calibration_ = load(path, "calibration");
  if (calibration_) {
    run_.SetInstallation(calibration_->R_deck_from_sensor);
    PublishCalibration();
  } else {
    Log(sensor_id_, "no calibration at " + path + " yet (dock calibration writes it)");
  }
  candidate_ = load(CandidatePath(), "candidate calibration");
  if (candidate_) {
    if (!candidates_.Write(dds::CalibrationMsg(*candidate_, dds::NowUtcUnixNs()))) SetError("candidate not written");
    Log(sensor_id_, "a candidate calibration waits for the operator: astrodeck calibration accept|reject --sensor " +
                        std::string(SensorIdName(sensor_id_)));
  }
}

std::string SensorService::CandidatePath() const {
  std::string path = CalibrationPath();
  const std::string suffix = ".yaml";
  if (path.size() > suffix.size() && path.compare(path.size() - suffix.size(), suffix.size(), suffix) == 0) {
    path.resize(path.size() - suffix.size());
  }
  return path + ".candidate.yaml";
}

std::string SensorService::CalibrationPath() const {
  if (!options_.calibration_file.empty()) return options_.calibration_file;
  if (!service_config_.calibration_file.empty()) return service_config_.calibration_file;
  return std::string("calibration-") + SensorIdName(sensor_id_) + ".yaml";
}

void SensorService::SetError(const std::string& error) {
  last_error_ = error.size() > kMaxErrorLength ? error.substr(0, kMaxErrorLength) : error;
  Log(sensor_id_, error);
}

void SensorService::PollInputs() {
  for (const msg::ShipPosition& m : positions_.TakeAll()) {
    const SiteConfig site = dds::SiteFromMsg(m);
    if (const ConfigIssues issues = site.Validate(); !issues.empty()) {
      SetError("ship position rejected: " + DescribeIssue(issues.front()));
      continue;
    }
    position_ = {site, m.utc_unix_ns(), true};
  }
  for (const msg::Weather& m : weather_reader_.TakeAll()) {
    const WeatherConfig weather = dds::WeatherFromMsg(m, environment_.weather);
    if (const ConfigIssues issues = weather.Validate(); !issues.empty()) {
      SetError("weather rejected: " + DescribeIssue(issues.front()));
      continue;
    }
    weather_ = {weather, m.utc_unix_ns(), true};
  }
  for (const auto& stamped : earth_orientation_reader_.TakeAllStamped()) {
    std::string why;
    EarthOrientationSeries series = dds::EarthOrientationSeriesFromMsg(stamped.sample, &why);
    if (!why.empty()) {
      SetError("Earth orientation series from participant " + stamped.writer_participant + " refused: " + why);
      continue;
    }
    if (earth_orientation_.UseServed(std::move(series), "the series served by participant " + stamped.writer_participant)) {
      Log(sensor_id_, "Earth orientation: " + earth_orientation_.Summary());
    }
  }
  for (const msg::ReferenceAttitude& m : references_.TakeAll()) {
    DockReference reference(dds::ShipAttitudeAnglesFromMsg(m));
    reference.sigma_heading_arcsec = m.sigma_heading_arcsec();
    reference.sigma_level_arcsec = m.sigma_level_arcsec();
    reference_ = {reference, m.utc_unix_ns(), true};
    reference_id_ = m.reference_id();
    // A running calibration keeps the reference it started with; another one aborts it.
    std::string why;
    if (!dock_.OfferReference({m.reference_id(), reference}, &why)) {
      Log(sensor_id_, why);
      SetError(why);
    }
    // The dock reference with the installation predicts the first frame's attitude.
    run_.SetShipAttitude(DpFromDeck(reference.attitude));
  }
}

std::string SensorService::InputProblems(std::int64_t frame_ns) const {
  std::string problems;
  auto add = [&](const std::string& text) { problems += (problems.empty() ? "" : "; ") + text; };
  char text[160];
  if (!position_.value) {
    add("no ship position");
  } else if (!position_.live) {
    add("no live ship position, using the configured site");
  } else if (const double age = SecondsBetween(position_.utc_unix_ns, frame_ns); age > service_config_.max_position_age_s) {
    std::snprintf(text, sizeof text, "ship position stale: %.1f s old (max %.1f s)", age,
                  service_config_.max_position_age_s);
    add(text);
  }
  if (!weather_.value) {
    add("no weather");
  } else if (!weather_.live) {
    add("no live weather, using the configured defaults");
  } else if (const double age = SecondsBetween(weather_.utc_unix_ns, frame_ns); age > weather_.value->max_age_s) {
    std::snprintf(text, sizeof text, "weather stale: %.1f s old (max %.1f s)", age, weather_.value->max_age_s);
    add(text);
  }
  return problems;
}

EarthOrientationConfig SensorService::EarthOrientationAt(std::int64_t frame_ns, std::string* problems) {
  const EarthOrientationLookup lookup = earth_orientation_.At(frame_ns);
  if (lookup.quality != earth_orientation_logged_) {
    earth_orientation_logged_ = lookup.quality;
    Log(sensor_id_, std::string("Earth orientation now ") + EarthOrientationQualityName(lookup.quality) +
                        (lookup.reason.empty() ? "" : ": " + lookup.reason));
  }
  if (lookup.degrades()) *problems += (problems->empty() ? "" : "; ") + lookup.reason;
  return lookup.values;
}

void SensorService::HandleImage(const msg::RawImage& image) {
  const auto started = std::chrono::steady_clock::now();
  ++frames_processed_;
  recent_frames_.push_back(std::chrono::steady_clock::now());
  frames_stopped_ = false;
  const std::int64_t frame_ns = image.utc_unix_ns();
  const std::uint64_t seq = image.frame_seq();
  degraded_reason_ = InputProblems(frame_ns);
  const EarthOrientationConfig earth_orientation = EarthOrientationAt(frame_ns, &degraded_reason_);

  FrameSolution solution;
  std::string error;
  const cv::Mat pixels = dds::ImageFromMsg(image, &error);
  const auto decoded = std::chrono::steady_clock::now();
  if (pixels.empty()) {
    solution.status = FrameStatus::kBadImage;
    solution.reason = "bad image: " + error;
  } else if (!position_.value || !weather_.value) {
    solution.status = FrameStatus::kBadConditions;
    solution.reason = degraded_reason_;
  } else {
    const double exposure_s = std::isfinite(image.exposure_s()) && image.exposure_s() > 0.0 ? image.exposure_s() : 0.0;
    const FrameConditions conditions{UtcFromUnixNs(frame_ns), *position_.value, *weather_.value,
                                     earth_orientation, exposure_s};
    solution = run_.Process(pixels, conditions);
  }
  if (!solution.ok()) {
    ++frames_rejected_;
    char prefix[64];
    std::snprintf(prefix, sizeof prefix, "frame %llu: ", static_cast<unsigned long long>(seq));
    SetError(prefix + std::string(FrameStatusName(solution.status)) + ": " + solution.reason);
  }
  const UtcTime utc = UtcFromUnixNs(frame_ns);

  if (!attitudes_.Write(dds::SensorAttitudeMsg(sensor_id_, seq, frame_ns, solution))) SetError("sensor attitude not written");
  if (solution.ok()) {
    if (!observations_.Write(dds::StarObservationsMsg(sensor_id_, seq, frame_ns, image.exposure_s(), solution))) {
      SetError("star observations not written");
    }
    PublishShipAttitude(frame_ns, solution);
  }

  if (dock_.collecting() && dock_.Add(solution, "frame " + std::to_string(seq), utc)) FinishCalibration();
  const auto finished = std::chrono::steady_clock::now();
  using Ms = std::chrono::duration<double, std::milli>;
  recent_stage_ms_.push_back({Ms(decoded - started).count(), solution.extraction_ms, solution.identification_ms,
                              solution.attitude_ms, Ms(finished - started).count()});
  if (recent_stage_ms_.size() > 100) recent_stage_ms_.pop_front();
}

void SensorService::PublishShipAttitude(std::int64_t frame_ns, const FrameSolution& solution) {
  if (!calibration_ || !solution.ok()) return;
  const DeckAttitudeEstimate deck = DeckAttitudeFromSensor(*solution.attitude.estimate, *calibration_);
  const msg::SolutionStatus status = degraded_reason_.empty() ? msg::SOLUTION_OK : msg::SOLUTION_DEGRADED;
  if (ship_attitudes_ != nullptr && !ship_attitudes_->Write(dds::ShipAttitudeMsg(static_cast<std::uint32_t>(sensor_id_), frame_ns, deck.R_dp_from_deck,
                                                  deck.covariance_deck, status))) {
    SetError("ship attitude not written");
  }
}

void SensorService::StartCalibration(const std::string& why) {
  dock_.Start(reference_.value ? std::optional<SessionReference>(SessionReference{reference_id_, *reference_.value})
                               : std::nullopt);
  Log(sensor_id_, "dock calibration started (" + why + ")");
}

void SensorService::AbortCalibration(const std::string& why) {
  if (dock_.Abort()) Log(sensor_id_, "dock calibration aborted (" + why + ")");
}

void SensorService::FinishCalibration() {
  // The reference the session started with (DockCalibration's), never a later one.
  const std::optional<SessionReference> session_reference = dock_.session_reference();
  const DockCalibrationOutcome outcome =
      dock_.Finish(session_reference ? std::optional<DockReference>(session_reference->value) : std::nullopt);
  if (outcome.status == DockCalibrationStatus::kNoReference) {
    SetError("calibration not computed: no reference attitude received (theodolite heading, level)");
    return;
  }
  if (!outcome.ok()) {
    SetError(outcome.reason);
    return;
  }
  const InstallationCalibration& calibration = *outcome.calibration;
  for (const std::string& warning : outcome.result.warnings) Log(sensor_id_, "warning: " + warning);
  // A moved installation is the operator's decision: a knocked mount, or a wrong reference.
  if (calibration_) {
    const CalibrationChange change = CompareCalibrations(*calibration_, calibration);
    if (change.rotation_arcsec > service_config_.candidate_threshold_arcsec) {
      OfferCandidate(calibration, change.rotation_arcsec);
      return;
    }
  }
  if (Activate(calibration, "dock calibration") && candidate_) {
    Log(sensor_id_, "the earlier candidate calibration is discarded: a new calibration agrees with the active one");
    DropCandidate();
  }
}

bool SensorService::Activate(const InstallationCalibration& calibration, const std::string& why) {
  std::string error;
  const std::string path = CalibrationPath();
  if (!io::WriteCalibrationFile(path, calibration, &error)) {
    SetError("calibration not saved: " + error);  // keep the previous one in use
    return false;
  }
  calibration_ = calibration;
  run_.SetInstallation(calibration.R_deck_from_sensor);
  char text[320];
  std::snprintf(text, sizeof text, "calibration saved to %s and in use (%s): A %.6f E %.6f g %.6f deg, %d frames, %d stars",
                path.c_str(), why.c_str(), calibration.angles.azimuth_rad * kRadToDeg,
                calibration.angles.elevation_rad * kRadToDeg, calibration.angles.roll_rad * kRadToDeg,
                calibration.frames_used, calibration.stars_used);
  Log(sensor_id_, text);
  PublishCalibration();
  return true;
}

void SensorService::OfferCandidate(const InstallationCalibration& calibration, double moved_arcsec) {
  std::string error;
  const std::string path = CandidatePath();
  if (!io::WriteCalibrationFile(path, calibration, &error)) {
    SetError("candidate calibration not saved: " + error);
    return;
  }
  candidate_ = calibration;
  if (!candidates_.Write(dds::CalibrationMsg(calibration, dds::NowUtcUnixNs()))) SetError("candidate not written");
  char text[256];
  std::snprintf(text, sizeof text,
                "candidate calibration: moved %.1f arcsec from the active one (limit %.1f), saved to %s, not in use; "
                "astrodeck calibration accept|reject --sensor %s",
                moved_arcsec, service_config_.candidate_threshold_arcsec, path.c_str(), SensorIdName(sensor_id_));
  SetError(text);
}

void SensorService::AcceptCandidate(const std::string& why) {
  if (!candidate_) {
    SetError("CALIBRATION_ACCEPT (" + why + ") without a candidate calibration: ignored");
    return;
  }
  if (Activate(*candidate_, "candidate accepted, " + why)) DropCandidate();
}

void SensorService::DropCandidate() {
  if (!candidate_) return;
  if (!candidates_.Dispose(dds::CalibrationMsg(*candidate_, 0))) SetError("candidate not withdrawn");
  const std::string path = CandidatePath();
  if (std::remove(path.c_str()) != 0 && errno != ENOENT) SetError("cannot remove " + path + ": " + std::strerror(errno));
  candidate_.reset();
}

void SensorService::PublishCalibration() {
  if (!calibration_) return;
  if (!calibrations_.Write(dds::CalibrationMsg(*calibration_, dds::NowUtcUnixNs()))) {
    SetError("installation calibration not written");
  }
}

void SensorService::HandleCommands() {
  for (const msg::CalibrationCommand& command : commands_.TakeAll()) {
    if (command.sensor_id() != static_cast<std::uint32_t>(sensor_id_)) continue;
    const std::string id = "request " + std::to_string(command.request_id());
    switch (command.command()) {
      case msg::CALIBRATION_START:
        StartCalibration(id);
        break;
      case msg::CALIBRATION_STOP:
        if (dock_.collecting()) {
          FinishCalibration();
        } else {
          SetError("CALIBRATION_STOP (" + id + ") while not calibrating: ignored");
        }
        break;
      case msg::CALIBRATION_ABORT:
        AbortCalibration(id);
        break;
      case msg::CALIBRATION_ACCEPT:
        AcceptCandidate(id);
        break;
      case msg::CALIBRATION_REJECT:
        if (candidate_) {
          Log(sensor_id_, "candidate calibration rejected (" + id + "); the active one stays");
          DropCandidate();
        } else {
          SetError("CALIBRATION_REJECT (" + id + ") without a candidate calibration: ignored");
        }
        break;
      case msg::CALIBRATION_COMMAND_NONE:
        break;
    }
  }
}

void SensorService::PublishStatus(std::int64_t now_ns) {
  const auto now = std::chrono::steady_clock::now();
  while (!recent_frames_.empty() && now - recent_frames_.front() > std::chrono::seconds(5)) recent_frames_.pop_front();
  msg::ServiceStatus m;
  m.service_id(service_id_);
  m.kind(msg::SERVICE_KIND_SENSOR);
  m.sensor_id(static_cast<std::uint32_t>(sensor_id_));
  m.mode(dock_.collecting() ? msg::SERVICE_MODE_CALIBRATING : msg::SERVICE_MODE_MEASURING);
  std::string degraded = degraded_reason_;
  if (frames_stopped_) {
    char text[96];
    std::snprintf(text, sizeof text, "no frames for more than %g s (raw-image deadline missed)", raw_image_deadline_s_);
    degraded = text + (degraded.empty() ? "" : "; " + degraded);
  }
  if (!calibration_ && !dock_.collecting()) degraded += std::string(degraded.empty() ? "" : "; ") + "no installation calibration";
  if (candidate_) degraded += std::string(degraded.empty() ? "" : "; ") + "a candidate calibration waits for the operator";
  m.state(degraded.empty() ? msg::SERVICE_STATE_OK : msg::SERVICE_STATE_DEGRADED);
  m.frame_rate_hz(static_cast<double>(recent_frames_.size()) / 5.0);
  m.frames_processed(frames_processed_);
  m.frames_rejected(frames_rejected_);
  m.frames_ignored(frames_ignored_);
  double medians[5] = {0, 0, 0, 0, 0};
  for (int k = 0; k < 5 && !recent_stage_ms_.empty(); ++k) {
    std::vector<double> values;
    for (const auto& stages : recent_stage_ms_) values.push_back(stages[static_cast<std::size_t>(k)]);
    std::nth_element(values.begin(), values.begin() + static_cast<std::ptrdiff_t>(values.size() / 2), values.end());
    medians[k] = values[values.size() / 2];
  }
  m.median_decode_ms(medians[0]);
  m.median_extract_ms(medians[1]);
  m.median_identify_ms(medians[2]);
  m.median_attitude_ms(medians[3]);
  m.median_total_ms(medians[4]);
  m.participant_guid(participant_.guid_prefix());
  m.utc_unix_ns(now_ns);
  std::string text = degraded.empty() ? last_error_ : degraded + (last_error_.empty() ? "" : " | last error: " + last_error_);
  if (text.size() > kMaxErrorLength) text.resize(kMaxErrorLength);
  m.last_error(text);
  if (!status_.Write(m)) Log(sensor_id_, "status not written");
}

void SensorService::Run(const std::atomic<bool>& stop) {
  Log(sensor_id_, "running on domain " + std::to_string(participant_.domain_id()) + ", mode " +
                      (dock_.collecting() ? "calibrate" : "measure"));
  const auto period = std::chrono::duration_cast<std::chrono::steady_clock::duration>(
      std::chrono::duration<double>(service_config_.status_period_s));
  next_status_ = std::chrono::steady_clock::now();
  while (!stop.load()) {
    try {
      if (images_.WaitForData(std::chrono::milliseconds(100))) {
        PollInputs();
        HandleCommands();
        for (const msg::RawImage& image : images_.TakeAll()) {
          if (image.sensor_id() != static_cast<std::uint32_t>(sensor_id_)) {
            // Another head's frame in this head's partition (a misconfigured camera, or a
            // replay of every head's frames: those are published to all heads) or no head at
            // all: counted, and an id that is no head is logged once.
            ++frames_ignored_;
            if ((image.sensor_id() < 1 || image.sensor_id() > kMaxSensorHeads) &&
                unknown_sensors_logged_.insert(image.sensor_id()).second) {
              Log(sensor_id_, "ignoring raw images with sensor_id " + std::to_string(image.sensor_id()) +
                                  " (no such head; counted in ServiceStatus.frames_ignored)");
            }
            continue;
          }
          PollInputs();
          HandleImage(image);
        }
      }
      PollInputs();
      HandleCommands();
      const std::uint64_t missed = images_.DeadlineMissedCount();
      if (missed != deadline_missed_seen_) {
        deadline_missed_seen_ = missed;
        if (frames_processed_ > 0 && !frames_stopped_) {
          frames_stopped_ = true;
          char text[80];
          std::snprintf(text, sizeof text, "raw images stopped: deadline of %g s missed", raw_image_deadline_s_);
          SetError(text);
        }
      }
      if (std::chrono::steady_clock::now() >= next_status_) {
        // A replaced Earth orientation file is taken at the next status tick.
        if (const io::EarthOrientationSource::Reload reload = earth_orientation_.ReloadIfChanged(); reload.changed) {
          Log(sensor_id_, reload.message);
          if (!reload.ok) SetError(reload.message);
        }
        PublishStatus(dds::NowUtcUnixNs());
        next_status_ += period;
        if (next_status_ < std::chrono::steady_clock::now()) next_status_ = std::chrono::steady_clock::now() + period;
      }
    } catch (const std::exception& e) {
      // Nothing may stop the service: report and go on with the next frame.
      ++frames_rejected_;
      SetError(std::string("internal error: ") + e.what());
    }
  }
  PublishStatus(dds::NowUtcUnixNs());
  Log(sensor_id_, "stopped after " + std::to_string(frames_processed_) + " frames");
}

}  // namespace astrodeck::sensor
