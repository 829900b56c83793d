// Every astrodeck topic: its name, its message type and the QoS profiles (in
// config/qos/astrodeck_qos.xml) that its writers and readers use. This is the only place
// that names topics and profiles; services refer to the constants.
#pragma once

#include <string>
#include <vector>

#include "astrodeck/core/config.hpp"

namespace astrodeck::dds {

// A topic and the XML profiles of its two sides.
struct TopicSpec {
  const char* name;
  const char* writer_profile;
  const char* reader_profile;
  const char* type_name;  // the registered DDS type name (IDL scoped name)
  // The DDS partition of endpoints made from this spec alone ("" = the default partition).
  // Raw images carry each head in its own partition, SensorPartition(id); their spec's
  // partition is the wildcard that matches every head (recorders, monitors).
  const char* partition = "";
  // A family of per-head topics: `name` ("astrodeck/star_observations") names the family (a
  // recording's channel, a tool's --topics entry) and is not itself on the wire; head A1
  // publishes on HeadTopicName(name, "A1") = "astrodeck/A1/star_observations". Distinct topic
  // names are what DDS Security grants can tell apart (Fast DDS 2.9.1 checks a grant's
  // topics, not its partitions), so only A1's identity may publish A1's outputs.
  bool per_head = false;
};

// One head of a per-head topic family, by name ("A1".."A8", SensorIdName).
struct ForHead {
  std::string name;
};
// The wire name of `head`'s topic in a family: the head goes before the last component
// ("astrodeck/star_observations", "A1" -> "astrodeck/A1/star_observations"; a prefixed
// family "echo/astrodeck/star_observations" -> "echo/astrodeck/A1/star_observations").
inline std::string HeadTopicName(const std::string& family, const std::string& head) {
  const std::size_t slash = family.rfind('/');
  if (slash == std::string::npos) return head + "/" + family;
  return family.substr(0, slash + 1) + head + family.substr(slash);
}
// Every head a family can have, "A1".."A8" (core's SensorId): what a tool that hears every
// head (a recorder, a replayer, a monitor) subscribes to or publishes on.
inline std::vector<std::string> AllHeadNames() {
  std::vector<std::string> heads;
  for (std::uint32_t i = 1; i <= kMaxSensorHeads; ++i) heads.push_back(SensorIdName(static_cast<SensorId>(i)));
  return heads;
}

// Per-head routing of raw images. A camera publishes its frames in the partition
// "sensor/<id>" (e.g. "sensor/A1") and that head's sensor service subscribes only to it, so
// across computers a sensor host never receives another head's 2 MiB frames (DDS matches
// partitions at discovery: nothing unmatched is sent). "sensor/*" matches every head. A
// sensor service's outputs (observations, attitude, calibrations) are per-head topic
// families instead (TopicSpec::per_head), which DDS Security can enforce.
inline constexpr const char* kSensorPartitionPrefix = "sensor/";
inline constexpr const char* kAllSensorsPartition = "sensor/*";
// "sensor/" + head name ("A1".."A8"); the caller passes SensorIdName(id).
inline std::string SensorPartition(const std::string& head_name) { return kSensorPartitionPrefix + head_name; }

// Participant profiles.
inline constexpr const char* kParticipantProfile = "astrodeck_participant";  // SHM + UDPv4
inline constexpr const char* kParticipantProfileLocal =
    "astrodeck_participant_local";  // SHM only: one host, no network traffic
// SHM + UDPv4, discovery through Fast DDS discovery servers instead of multicast (ship
// networks without multicast); the servers come from ParticipantOptions::discovery_servers.
inline constexpr const char* kParticipantProfileDs = "astrodeck_participant_ds";

// Endpoint profiles.
inline constexpr const char* kRawImageWriterProfile = "raw_image_writer";
inline constexpr const char* kRawImageReaderProfile = "raw_image_reader";
// For sensor services: reports a camera that stays silent longer than the deadline.
inline constexpr const char* kRawImageDeadlineReaderProfile = "raw_image_reader_deadline";
inline constexpr const char* kStreamWriterProfile = "stream_writer";
// StarObservations: the stream QoS plus an offered 1 s deadline.
inline constexpr const char* kObservationWriterProfile = "observation_writer";
// For fusion: reports a head whose observations stay silent longer than the deadline.
inline constexpr const char* kObservationDeadlineReaderProfile = "observation_reader_deadline";
inline constexpr const char* kStreamReaderProfile = "stream_reader";
inline constexpr const char* kCalibrationWriterProfile = "calibration_writer";
inline constexpr const char* kCalibrationReaderProfile = "calibration_reader";
inline constexpr const char* kStateWriterProfile = "state_writer";
inline constexpr const char* kStateReaderProfile = "state_reader";
inline constexpr const char* kCommandWriterProfile = "command_writer";
inline constexpr const char* kCommandReaderProfile = "command_reader";

namespace topics {

// msg::RawImage
// Per head: written in SensorPartition(head), read by its sensor service there.
inline constexpr TopicSpec kRawImage{"astrodeck/raw_image", kRawImageWriterProfile,
                                     kRawImageReaderProfile,
    "astrodeck::msg::RawImage", kAllSensorsPartition};
// msg::StarObservations. A per-head family, like the sensor attitude and both calibration
// topics: head A1's sensor service writes "astrodeck/A1/star_observations"; a reader of the
// spec alone hears every head, Reader(participant, spec, ForHead{"A1"}) one.
inline constexpr TopicSpec kStarObservations{"astrodeck/star_observations",
                                             kObservationWriterProfile, kStreamReaderProfile,
    "astrodeck::msg::StarObservations", "", true};
// msg::SensorAttitude
inline constexpr TopicSpec kSensorAttitude{"astrodeck/sensor_attitude", kStreamWriterProfile,
                                           kStreamReaderProfile,
    "astrodeck::msg::SensorAttitude", "", true};
// msg::InstallationCalibration
inline constexpr TopicSpec kInstallationCalibration{"astrodeck/installation_calibration",
                                                    kCalibrationWriterProfile,
                                                    kCalibrationReaderProfile,
    "astrodeck::msg::InstallationCalibration", "", true};
// msg::ShipAttitude
inline constexpr TopicSpec kShipAttitude{"astrodeck/ship_attitude", kStreamWriterProfile,
                                         kStreamReaderProfile,
    "astrodeck::msg::ShipAttitude"};
// msg::RadarMountAttitude
inline constexpr TopicSpec kRadarMountAttitude{"astrodeck/radar_mount_attitude",
                                               kStreamWriterProfile, kStreamReaderProfile,
    "astrodeck::msg::RadarMountAttitude"};
// msg::ShipPosition
inline constexpr TopicSpec kShipPosition{"astrodeck/ship_position", kStreamWriterProfile,
                                         kStreamReaderProfile,
    "astrodeck::msg::ShipPosition"};
// msg::Weather
inline constexpr TopicSpec kWeather{"astrodeck/weather", kStateWriterProfile,
                                    kStateReaderProfile,
    "astrodeck::msg::Weather"};
// msg::ReferenceAttitude
inline constexpr TopicSpec kReferenceAttitude{"astrodeck/reference_attitude",
                                              kCalibrationWriterProfile,
                                              kCalibrationReaderProfile,
    "astrodeck::msg::ReferenceAttitude"};
// msg::ServiceStatus
inline constexpr TopicSpec kServiceStatus{"astrodeck/service_status", kStateWriterProfile,
                                          kStateReaderProfile,
    "astrodeck::msg::ServiceStatus"};
// msg::CalibrationCommand
inline constexpr TopicSpec kCalibrationCommand{"astrodeck/calibration_command",
                                               kCommandWriterProfile, kCommandReaderProfile,
    "astrodeck::msg::CalibrationCommand"};

// msg::HeadAlignment
inline constexpr TopicSpec kHeadAlignment{"astrodeck/head_alignment", kStreamWriterProfile, kStreamReaderProfile,
                                          "astrodeck::msg::HeadAlignment"};
// msg::AngularRate
inline constexpr TopicSpec kAngularRate{"astrodeck/angular_rate", kStreamWriterProfile, kStreamReaderProfile,
                                        "astrodeck::msg::AngularRate"};
// msg::InstallationCalibration: a new calibration that moved more than the sensor's
// service.candidate_threshold_arcsec from the active one, waiting for the operator's accept
// or reject (CalibrationCommand). Never used by fusion; disposed when decided.
inline constexpr TopicSpec kCalibrationCandidate{"astrodeck/calibration_candidate", kCalibrationWriterProfile,
                                                 kCalibrationReaderProfile,
                                                 "astrodeck::msg::InstallationCalibration", "", true};
// msg::EarthOrientationSeries: the IERS series served by one host (state: durable, the
// latest per source), for sensor services without a file of their own.
inline constexpr TopicSpec kEarthOrientation{"astrodeck/earth_orientation", kStateWriterProfile, kStateReaderProfile,
                                             "astrodeck::msg::EarthOrientationSeries"};
// Every topic above, for tools that handle all of them (recorders, monitors, tests).
inline constexpr TopicSpec kAll[] = {
    kRawImage,          kStarObservations,   kSensorAttitude, kInstallationCalibration,
    kShipAttitude,      kRadarMountAttitude, kShipPosition,   kWeather,
    kReferenceAttitude, kServiceStatus,      kCalibrationCommand, kHeadAlignment,
    kAngularRate,       kCalibrationCandidate, kEarthOrientation,
};

}  // namespace topics
}  // namespace astrodeck::dds
