#include "fusion_service.hpp"

#include <cmath>
#include <cstdio>
#include <exception>
#include <stdexcept>

#include "astrodeck/dds/convert.hpp"
#include "astrodeck/io/calibration_file.hpp"
#include "astrodeck/io/config_loader.hpp"

namespace astrodeck::fusion {
namespace {

constexpr std::size_t kMaxErrorLength = 256;  // ServiceStatus.last_error is string<256>
using Clock = std::chrono::steady_clock;

FusionConfig LoadConfig(const std::string& path) {
  io::Loaded<FusionConfig> loaded = io::LoadFusionConfig(path);
  if (!loaded.ok()) throw std::runtime_error(loaded.ErrorText());
  return loaded.value;
}

void Log(const std::string& text) { std::fprintf(stderr, "astrodeck-fusion: %s\n", text.c_str()); }

std::vector<std::string> HeadNames(const FusionConfig& config) {
  std::vector<std::string> names;
  for (const FusionHeadConfig& head : config.heads) names.push_back(SensorIdName(head.id));
  return names;
}

Clock::duration Seconds(double s) {
  return std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(s));
}

}  // namespace

FusionService::FusionService(const ServiceOptions& options)
    : options_(options),
      config_(LoadConfig(options.fusion_file)),
      engine_(config_),
      participant_(options.participant),
      // Only the configured heads' topics: the deadline and liveliness counts are theirs.
      observations_(participant_, dds::topics::kStarObservations.name, dds::kObservationDeadlineReaderProfile,
                    dds::topics::kStarObservations.partition, HeadNames(config_)),
      calibrations_(participant_, dds::topics::kInstallationCalibration, HeadNames(config_)),
      sensor_status_(participant_, dds::topics::kServiceStatus),
      rates_(participant_, dds::topics::kAngularRate),
      ship_(participant_, dds::topics::kShipAttitude),
      mounts_(participant_, dds::topics::kRadarMountAttitude),
      alignment_(participant_, dds::topics::kHeadAlignment),
      status_(participant_, dds::topics::kServiceStatus) {
  for (const auto& [head, path] : options.calibration_files) {
    io::Loaded<InstallationCalibration> loaded = io::ReadCalibrationFile(path);
    if (!loaded.ok()) throw std::runtime_error("calibration " + path + ":\n" + loaded.ErrorText());
    if (loaded.value.sensor != head) {
      throw std::runtime_error(path + ": calibration of " + std::string(SensorIdName(loaded.value.sensor)) + ", given for " +
                               SensorIdName(head));
    }
    if (!engine_.SetCalibration(loaded.value)) throw std::runtime_error(path + ": " + loaded.value.Check());
    Log("calibration of " + std::string(SensorIdName(head)) + " from " + path + " (until one arrives on DDS)");
  }
  last_output_ = Clock::now();
}

void FusionService::SetError(const std::string& error) {
  last_error_ = error.size() > kMaxErrorLength ? error.substr(0, kMaxErrorLength) : error;
  Log(error);
}

void FusionService::PollCalibrations() {
  auto configured = [&](SensorId id) {
    for (const FusionHeadConfig& head : config_.heads) {
      if (head.id == id) return true;
    }
    return false;
  };
  for (auto& stamped : sensor_status_.TakeAllStamped()) {
    const msg::ServiceStatus& m = stamped.sample;
    if (m.kind() != msg::SERVICE_KIND_SENSOR || m.sensor_id() < 1 || m.sensor_id() > kMaxSensorHeads) continue;
    if (m.participant_guid() != stamped.writer_participant) continue;  // a spoof, or a replayed recording
    sensor_service_[static_cast<SensorId>(m.sensor_id())] = stamped.writer_participant;
  }
  std::set<SensorId> changed;
  for (auto& stamped : calibrations_.TakeAllStamped()) {
    const InstallationCalibration calibration = dds::CalibrationFromMsg(stamped.sample);
    if (!configured(calibration.sensor)) continue;  // another fusion's head
    offered_calibrations_[calibration.sensor][stamped.writer_participant] = calibration;
    changed.insert(calibration.sensor);
  }
  for (auto& [head, offers] : offered_calibrations_) {
    const char* name = SensorIdName(head);
    std::string chosen;
    const auto service = sensor_service_.find(head);
    if (service != sensor_service_.end()) {
      // Only the head's own service; older writers (a restarted service) are forgotten.
      for (auto it = offers.begin(); it != offers.end();) {
        if (it->first == service->second) {
          ++it;
          continue;
        }
        if (reported_claims_.insert({head, it->first}).second) {
          SetError(std::string("calibration of ") + name + " from participant " + it->first + " ignored: the " + name +
                   " service is " + service->second);
        }
        it = offers.erase(it);
      }
      if (offers.count(service->second) != 0) chosen = service->second;
    } else if (!offers.empty()) {
      const auto current = calibration_writer_.find(head);
      chosen = current != calibration_writer_.end() && offers.count(current->second) != 0 ? current->second
                                                                                          : offers.begin()->first;
      if (offers.size() > 1 && reported_claims_.insert({head, "several"}).second) {
        std::string list;
        for (const auto& [writer, calibration] : offers) list += (list.empty() ? "" : ", ") + writer;
        SetError(std::to_string(offers.size()) + " writers claim the calibration of " + name + " (participants " + list +
                 "): using " + chosen + "'s until the " + name + " service's status names one");
      }
    }
    if (chosen.empty()) continue;
    const bool new_writer = calibration_writer_[head] != chosen;
    if (!new_writer && changed.count(head) == 0) continue;
    const InstallationCalibration& calibration = offers.at(chosen);
    calibration_writer_[head] = chosen;
    if (!engine_.SetCalibration(calibration)) {
      SetError(std::string("calibration of ") + name + " rejected: " + calibration.Check());
      continue;
    }
    Log(std::string("calibration of ") + name + " received from participant " + chosen);
  }
}

void FusionService::PollRates() {
  for (const msg::AngularRate& m : rates_.TakeAll()) {
    const AngularRateSample rate = dds::AngularRateFromMsg(m);
    if (!rate.omega_deck.allFinite() || !(rate.covariance_deck(0, 0) > 0.0) || !std::isfinite(rate.covariance_deck(0, 0))) {
      ++rejected_;
      SetError("angular rate rejected: not finite, or sigma <= 0");
      continue;
    }
    engine_.AddAngularRate(rate);
  }
}

std::optional<SensorId> FusionService::EpochHead() const {
  std::int64_t newest = 0;
  for (const auto& [head, frame] : latest_) newest = std::max(newest, frame.utc_unix_ns);
  const auto max_age_ns = static_cast<std::int64_t>(config_.max_sensor_age_s * 1e9);
  for (const FusionHeadConfig& head : config_.heads) {
    const auto found = latest_.find(head.id);
    if (found != latest_.end() && newest - found->second.utc_unix_ns <= max_age_ns) return head.id;
  }
  return std::nullopt;
}

bool FusionService::EpochReady(const HeadFrame& epoch_frame) const {
  std::int64_t newest = 0;
  for (const auto& [head, frame] : latest_) newest = std::max(newest, frame.utc_unix_ns);
  const auto max_age_ns = static_cast<std::int64_t>(config_.max_sensor_age_s * 1e9);
  const auto skew_ns = static_cast<std::int64_t>(config_.max_skew_s * 1e9);
  for (const auto& [head, frame] : latest_) {
    if (head == epoch_frame.head || newest - frame.utc_unix_ns > max_age_ns) continue;  // missing heads are not awaited
    if (frame.utc_unix_ns < epoch_frame.utc_unix_ns - skew_ns) return false;
  }
  return true;
}

void FusionService::TakeObservations() {
  for (const msg::StarObservations& m : observations_.TakeAll()) {
    HeadFrame frame = dds::HeadFrameFromMsg(m);
    bool configured = false;
    for (const FusionHeadConfig& head : config_.heads) configured |= head.id == frame.head;
    if (!configured) continue;
    const auto previous = latest_.find(frame.head);
    if (previous != latest_.end() && frame.utc_unix_ns <= previous->second.utc_unix_ns) {
      ++rejected_;
      SetError(std::string(SensorIdName(frame.head)) + " frame not after its previous one: left out");
      continue;
    }
    latest_[frame.head] = frame;
    received_at_[frame.head] = Clock::now();
    reported_silent_.erase(frame.head);  // back: its next stop is reported again
    if (EpochHead() == frame.head && frame.utc_unix_ns > last_epoch_unix_ns_) {
      if (pending_) FuseAndPublish(*pending_);  // a newer epoch: the waiting one goes now
      pending_ = frame;
      pending_since_ = Clock::now();
    }
  }
  if (pending_ && (EpochReady(*pending_) || Clock::now() - pending_since_ >= Seconds(config_.max_skew_s))) {
    FuseAndPublish(*pending_);
    pending_.reset();
  }
}

void FusionService::FuseAndPublish(const HeadFrame& epoch_frame) {
  // The epoch's head and every other head whose latest frame is recent: a head older than
  // max_sensor_age_s is missing, not offered. (The engine takes its epoch from the first
  // configured head it is given: offered A1's last frame from before its link went down, it
  // would publish that old attitude again and again as A2's epochs arrive.)
  const auto max_age_ns = static_cast<std::int64_t>(config_.max_sensor_age_s * 1e9);
  std::vector<HeadFrame> frames{epoch_frame};
  for (const auto& [head, frame] : latest_) {
    if (head != epoch_frame.head && epoch_frame.utc_unix_ns - frame.utc_unix_ns <= max_age_ns) frames.push_back(frame);
  }
  const FusionEpoch epoch = engine_.Fuse(frames);
  const FusedAttitude& ship = epoch.ship;
  if (!ship_.Write(dds::FusedShipAttitudeMsg(ship))) SetError("ship attitude not written");
  const msg::SolutionStatus status = dds::SolutionStatusFromFusion(ship.status);
  if (ship.valid()) {
    for (const MountAttitude& mount : epoch.mounts) {
      if (!mounts_.Write(dds::RadarMountAttitudeMsg(mount, ship.epoch_unix_ns, status))) SetError("mount attitude not written");
    }
  } else {
    for (const RadarMountConfig& mount : config_.radar_mounts) {
      (void)mounts_.Write(dds::InvalidRadarMountAttitudeMsg(mount.id, ship.epoch_unix_ns));
    }
  }
  for (const HeadPairAlignment& pair : epoch.alignment) {
    if (pair.updated_unix_ns == ship.epoch_unix_ns && !alignment_.Write(dds::HeadAlignmentMsg(pair))) {
      SetError("head alignment not written");
    }
  }
  if (ship.status != last_status_) {
    Log(std::string("now ") + FusionStatusName(ship.status) + " (" + ship.HeadsUsedText() + "): " + ship.reason);
  }
  last_status_ = ship.status;
  last_reason_ = ship.reason;
  last_epoch_unix_ns_ = epoch_frame.utc_unix_ns;
  last_output_ = Clock::now();
  invalid_published_ = false;
  ++epochs_;
}

void FusionService::PublishInvalid(std::int64_t now_ns, const std::string& why) {
  FusedAttitude invalid;
  invalid.epoch_unix_ns = now_ns;
  invalid.reason = why;
  (void)ship_.Write(dds::FusedShipAttitudeMsg(invalid));
  for (const RadarMountConfig& mount : config_.radar_mounts) (void)mounts_.Write(dds::InvalidRadarMountAttitudeMsg(mount.id, now_ns));
  if (last_status_ != FusionStatus::kInvalid) Log("now invalid: " + why);
  last_status_ = FusionStatus::kInvalid;
  last_reason_ = why;
}

void FusionService::PublishStatus(std::int64_t now_ns) {
  msg::ServiceStatus m;
  m.service_id(options_.service_id);
  m.kind(msg::SERVICE_KIND_FUSION);
  m.sensor_id(0);
  m.mode(msg::SERVICE_MODE_MEASURING);
  m.state(last_status_ == FusionStatus::kFused    ? msg::SERVICE_STATE_OK
          : last_status_ == FusionStatus::kSingle ? msg::SERVICE_STATE_DEGRADED
                                                  : msg::SERVICE_STATE_ERROR);
  m.frames_processed(epochs_);
  m.frames_rejected(rejected_);
  m.participant_guid(participant_.guid_prefix());
  m.utc_unix_ns(now_ns);
  std::string text = last_status_ == FusionStatus::kFused ? last_error_
                     : last_error_.empty()                  ? last_reason_
                                                            : last_reason_ + " | last error: " + last_error_;
  if (text.size() > kMaxErrorLength) text.resize(kMaxErrorLength);
  m.last_error(text);
  if (!status_.Write(m)) Log("status not written");
}

void FusionService::CheckInputHealth() {
  // Deadline (QoS observation_reader_deadline): a head whose observations stopped. The event
  // is per instance; the heads silent for longer than the deadline are named from their
  // arrival times.
  const std::uint64_t missed = observations_.DeadlineMissedCount();
  if (missed != deadline_missed_seen_) {
    deadline_missed_seen_ = missed;
    const double deadline_s = observations_.DeadlinePeriodSeconds().value_or(0.0);
    std::string silent;  // the heads newly silent: each stop is reported once, not every period
    for (const FusionHeadConfig& head : config_.heads) {
      const auto found = received_at_.find(head.id);
      if (found != received_at_.end() && Clock::now() - found->second > Seconds(deadline_s) &&
          reported_silent_.insert(head.id).second) {
        silent += std::string(silent.empty() ? "" : ", ") + SensorIdName(head.id);
      }
    }
    if (!silent.empty()) {
      char text[64];
      std::snprintf(text, sizeof text, " stopped (star-observation deadline of %g s missed)", deadline_s);
      SetError(silent + text);
    }
  }
  // Liveliness (5 s lease): a sensor service that died or hangs. A writer whose lease runs
  // out, or whose participant is gone, is no longer counted alive.
  const std::uint64_t lost = observations_.LivelinessLostCount();
  const int alive = observations_.AliveWriterCount();
  if (lost != liveliness_lost_seen_ || alive < alive_writers_seen_) {
    SetError("a star-observation writer lost liveliness: " + std::to_string(alive) + " alive for " +
             std::to_string(config_.heads.size()) + " heads");
  }
  liveliness_lost_seen_ = lost;
  alive_writers_seen_ = alive;
}

void FusionService::Run(const std::atomic<bool>& stop) {
  Log("running on domain " + std::to_string(participant_.domain_id()) + ", " + std::to_string(config_.heads.size()) +
      " heads, reference " + SensorIdName(config_.heads.front().id));
  const Clock::duration period = Seconds(options_.status_period_s);
  Clock::time_point next_status = Clock::now();
  while (!stop.load()) {
    try {
      const bool data = observations_.WaitForData(std::chrono::milliseconds(10));
      PollCalibrations();
      PollRates();
      if (data || pending_) TakeObservations();
      CheckInputHealth();
      const Clock::time_point now = Clock::now();
      // No epoch for longer than a head may be old: say so; never repeat an old attitude.
      if (now - last_output_ > Seconds(config_.max_sensor_age_s) && (!invalid_published_ || now >= next_status)) {
        PublishInvalid(dds::NowUtcUnixNs(), "no head for " + std::to_string(config_.max_sensor_age_s) + " s");
        invalid_published_ = true;
      }
      if (now >= next_status) {
        PublishStatus(dds::NowUtcUnixNs());
        next_status += period;
        if (next_status < now) next_status = now + period;
      }
    } catch (const std::exception& e) {
      ++rejected_;
      SetError(std::string("internal error: ") + e.what());
    }
  }
  PublishStatus(dds::NowUtcUnixNs());
}

}  // namespace astrodeck::fusion
