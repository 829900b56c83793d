// Every astrodeck topic: its name, its message type and the QoS profiles (in
// config/qos/astrodeck_qos.xml) that its writers and readers use. This is the only place
// that names topics and profiles; services refer to the constants.
#pragma once

#include <string>

namespace astrodeck::dds {

// A topic and the XML profiles of its two sides.
struct TopicSpec {
  const char* name;
  const char* writer_profile;
  const char* reader_profile;
  const char* type_name;  // the registered DDS type name (IDL scoped name)
  // The DDS partition of endpoints made from this spec alone ("" = the default partition).
  // Per-head topics (raw images) carry each head in its own partition, SensorPartition(id);
  // their spec's partition is the wildcard that matches every head (recorders, monitors).
  const char* partition = "";
};

// Per-head routing. A camera publishes its frames in the partition "sensor/<id>" (e.g.
// "sensor/A1") and that head's sensor service subscribes only to it, so across computers a
// sensor host never receives another head's 2 MiB frames (DDS matches partitions at
// discovery: nothing unmatched is sent). "sensor/*" matches every head. A sensor service
// writes its per-head outputs (observations, attitude, calibrations) in its head's partition
// too: the DDS Security grants give each head's identity that partition only.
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
// msg::StarObservations. Per head, like the sensor attitude and both calibration topics: each
// sensor service writes in its head's partition, SensorPartition(head) (the DDS Security
// grants name it; Fast DDS 2.9.1 does not enforce a grant's partitions, docs/security.md);
// readers of the spec hear every head.
inline constexpr TopicSpec kStarObservations{"astrodeck/star_observations",
                                             kObservationWriterProfile, kStreamReaderProfile,
    "astrodeck::msg::StarObservations", kAllSensorsPartition};
// msg::SensorAttitude
inline constexpr TopicSpec kSensorAttitude{"astrodeck/sensor_attitude", kStreamWriterProfile,
                                           kStreamReaderProfile,
    "astrodeck::msg::SensorAttitude", kAllSensorsPartition};
// msg::InstallationCalibration
inline constexpr TopicSpec kInstallationCalibration{"astrodeck/installation_calibration",
                                                    kCalibrationWriterProfile,
                                                    kCalibrationReaderProfile,
    "astrodeck::msg::InstallationCalibration", kAllSensorsPartition};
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
                                                 "astrodeck::msg::InstallationCalibration", kAllSensorsPartition};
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
