// astrodeck-fusion: the ship attitude from all heads, live. DDS in (each head's
// StarObservations, the durable InstallationCalibration, an optional AngularRate), the core
// fusion engine (core/fusion_engine.hpp), DDS out (ShipAttitude SOURCE_ID_FUSED, a
// RadarMountAttitude per mount, a HeadAlignment per pair of heads, ServiceStatus).
// docs/services.md describes the topics and states.
//
// EPOCHS. The fused epochs are the reference head's frames (the first head of the fusion file
// whose latest frame is not older than max_sensor_age_s against the newest of all heads). An
// epoch is fused as soon as every other such head has a frame at most max_skew_s before it, or
// after max_skew_s of waiting (wall clock) at most, so simultaneous exposures are fused
// together and a late head never holds the output back for longer.
//
// INPUT HEALTH. StarObservations are read with a 1 s deadline and a 5 s liveliness lease
// (QoS profile observation_reader_deadline): a head that stops, and a sensor service that
// dies or hangs, are named in the status's last_error. Fusion does not wait for these events
// to degrade: a head older than max_sensor_age_s is left out of the next epoch anyway.
// SensorAttitude is not read: the joint solve uses the stars themselves.
//
// Never throws out of Run(): a bad input becomes a status and a last_error.
#pragma once

#include <atomic>
#include <chrono>
#include <cstdint>
#include <map>
#include <optional>
#include <set>
#include <string>

#include "astrodeck/core/fusion_engine.hpp"
#include "astrodeck/dds/participant.hpp"
#include "astrodeck/dds/reader.hpp"
#include "astrodeck/dds/topics.hpp"
#include "astrodeck/dds/writer.hpp"

namespace astrodeck::fusion {

struct ServiceOptions {
  std::string fusion_file;                         // --config
  std::map<SensorId, std::string> calibration_files;  // --calibration HEAD=FILE: used until one arrives on DDS
  std::uint32_t service_id = 200;
  double status_period_s = 1.0;
  dds::ParticipantOptions participant;
};

class FusionService {
 public:
  // Loads the fusion file and the fallback calibrations; creates the DDS endpoints. Throws
  // std::runtime_error with readable text (file, key) on a bad start.
  explicit FusionService(const ServiceOptions& options);

  // Processes until `stop` becomes true.
  void Run(const std::atomic<bool>& stop);

 private:
  void PollCalibrations();
  void PollRates();
  void TakeObservations();
  // The head whose frames give the epochs now (nullopt: no head).
  std::optional<SensorId> EpochHead() const;
  bool EpochReady(const HeadFrame& epoch_frame) const;
  void FuseAndPublish(const HeadFrame& epoch_frame);
  void PublishInvalid(std::int64_t now_ns, const std::string& why);
  void PublishStatus(std::int64_t now_ns);
  // Reports the inputs' deadline misses and liveliness losses (QoS events) in the status.
  void CheckInputHealth();
  void SetError(const std::string& error);

  ServiceOptions options_;
  FusionConfig config_;
  FusionEngine engine_;

  dds::Participant participant_;
  dds::Reader<msg::StarObservations> observations_;
  dds::Reader<msg::InstallationCalibration> calibrations_;
  dds::Reader<msg::ServiceStatus> sensor_status_;  // which participant is each head's service
  dds::Reader<msg::AngularRate> rates_;
  dds::Writer<msg::ShipAttitude> ship_;
  dds::Writer<msg::RadarMountAttitude> mounts_;
  dds::Writer<msg::HeadAlignment> alignment_;
  dds::Writer<msg::ServiceStatus> status_;

  // Calibrations by head and writer participant, the writer whose one is in use, and each
  // head's service participant (a ServiceStatus written by the participant it announces).
  // A calibration from anyone but the head's service is not used once the service is known;
  // until then, two writers claiming one head are reported and the first one is kept.
  std::map<SensorId, std::map<std::string, InstallationCalibration>> offered_calibrations_;
  std::map<SensorId, std::string> calibration_writer_;
  std::map<SensorId, std::string> sensor_service_;
  std::set<std::pair<SensorId, std::string>> reported_claims_;
  std::map<SensorId, HeadFrame> latest_;             // each head's latest frame
  std::map<SensorId, std::chrono::steady_clock::time_point> received_at_;  // when it arrived
  std::uint64_t deadline_missed_seen_ = 0;
  std::set<SensorId> reported_silent_;  // heads reported stopped, until their next frame
  std::uint64_t liveliness_lost_seen_ = 0;
  int alive_writers_seen_ = 0;
  std::optional<HeadFrame> pending_;                 // an epoch waiting for the other heads
  std::chrono::steady_clock::time_point pending_since_;
  std::int64_t last_epoch_unix_ns_ = 0;              // last fused epoch (never fused twice)
  std::chrono::steady_clock::time_point last_output_;
  bool invalid_published_ = false;
  FusionStatus last_status_ = FusionStatus::kInvalid;
  std::string last_reason_ = "starting";
  std::string last_error_;
  std::uint64_t epochs_ = 0;
  std::uint64_t rejected_ = 0;
};

}  // namespace astrodeck::fusion
