// The one place where astrodeck::msg wire types and core types meet.
//
// Wire: quaternions (w, x, y, z); 3x3 matrices double[9] row-major; angles in degrees;
// times int64 ns on the UTC POSIX scale. Core: Eigen types, radians (frames.hpp).
// Conversions are exact copies (no normalisation, no wrapping) except the degree/radian
// scaling, so a round trip changes a value by at most one rounding of that scaling.
#pragma once

#include <array>
#include <chrono>
#include <cstdint>

#include <opencv2/core.hpp>
#include <string>

#include "astrodeck/core/calibration.hpp"
#include "astrodeck/core/config.hpp"
#include "astrodeck/core/earth_orientation.hpp"
#include "astrodeck/core/frames.hpp"
#include "astrodeck/core/fusion.hpp"
#include "astrodeck/core/head_alignment.hpp"
#include "astrodeck/core/pipeline.hpp"
#include "astrodeck/dds/types.hpp"

namespace astrodeck::dds {

// --- quaternions (Hamilton; q_a_from_b.toRotationMatrix() == R_a_from_b) ----------------
msg::Quaternion MsgFromQuat(const Quat& q);
Quat QuatFromMsg(const msg::Quaternion& q);

// --- 3x3 matrices and covariances, row-major: element (r, c) at index 3 r + c -----------
std::array<double, 9> RowMajorFromMat3(const Mat3& m);
Mat3 Mat3FromRowMajor(const std::array<double, 9>& a);

// --- vectors ------------------------------------------------------------------------------
std::array<double, 3> ArrayFromVec3(const Vec3& v);
Vec3 Vec3FromArray(const std::array<double, 3>& a);

// --- Euler angles: degrees on the wire, radians in core ---------------------------------
// Ship attitude (heading K, pitch P, roll R).
ShipAttitudeAngles ShipAttitudeAnglesFromMsg(const msg::ShipAttitude& m);
void SetAngles(const ShipAttitudeAngles& angles, msg::ShipAttitude* m);
// Dock truth, same angles.
ShipAttitudeAngles ShipAttitudeAnglesFromMsg(const msg::ReferenceAttitude& m);
void SetAngles(const ShipAttitudeAngles& angles, msg::ReferenceAttitude* m);
// The reference ship attitude an installation calibration was solved against.
ShipAttitudeAngles ReferenceAnglesFromMsg(const msg::InstallationCalibration& m);
void SetReferenceAngles(const ShipAttitudeAngles& angles, msg::InstallationCalibration* m);
// Radar mount: the same Euler structure with the mount frame in place of the deck frame.
ShipAttitudeAngles MountAttitudeAnglesFromMsg(const msg::RadarMountAttitude& m);
void SetAngles(const ShipAttitudeAngles& angles, msg::RadarMountAttitude* m);
// Installation (azimuth A, elevation E, roll g) of a sensor on the deck.
InstallationAngles InstallationAnglesFromMsg(const msg::InstallationCalibration& m);
void SetAngles(const InstallationAngles& angles, msg::InstallationCalibration* m);

// --- live inputs: ship position, weather, dock reference -----------------------------------
// The site of a position fix (velocity is not part of SiteConfig). Not validated here: the
// receiver checks SiteConfig::Validate() and reports what it refuses.
SiteConfig SiteFromMsg(const msg::ShipPosition& m);
// Position and velocity (north, east, up; m/s) with the source and the fix time.
msg::ShipPosition ShipPositionMsg(std::uint32_t source_id, std::int64_t utc_unix_ns, const SiteConfig& site,
                                  const Vec3& velocity_neu_mps);
// Weather from the wire; max_age_s is not on the wire and comes from `defaults`.
WeatherConfig WeatherFromMsg(const msg::Weather& m, const WeatherConfig& defaults);
msg::Weather WeatherMsg(std::uint32_t station_id, std::int64_t utc_unix_ns, const WeatherConfig& weather);
msg::ReferenceAttitude ReferenceAttitudeMsg(std::uint32_t reference_id, std::int64_t utc_unix_ns,
                                            const ShipAttitudeAngles& angles);
// The Earth orientation series on the wire holds at most kMaxEarthOrientationDays days: the
// series' last ones when it is longer (its newest observations and the predictions).
inline constexpr std::size_t kMaxEarthOrientationDays = 800;
msg::EarthOrientationSeries EarthOrientationSeriesMsg(std::uint32_t source_id, std::int64_t utc_unix_ns,
                                                      const EarthOrientationSeries& series);
// The series from the wire, checked (consecutive days, values in range); empty with *why set
// when refused.
EarthOrientationSeries EarthOrientationSeriesFromMsg(const msg::EarthOrientationSeries& m, std::string* why);

// --- images: msg::RawImage <-> cv::Mat (CV_16UC1 / CV_8UC1, row 0 at the top) -----------
// Copies pixels row-major, 16-bit little-endian. Fills width, height, encoding and data only.
void SetImage(const cv::Mat& image, msg::RawImage* m);
// The image, or an empty Mat with *error set when the sample is inconsistent (size, encoding).
cv::Mat ImageFromMsg(const msg::RawImage& m, std::string* error);

// --- pipeline results ------------------------------------------------------------------
msg::AttitudeStatus AttitudeStatusFromFrame(FrameStatus status);
msg::AttitudeMode AttitudeModeFromIdentification(IdentificationMode mode);
// The solve CSV's name of a recorded status (FrameStatusName's; NO_MATCH also stands for
// ambiguous), "degraded" or "unknown".
const char* AttitudeStatusName(msg::AttitudeStatus status);
// Status, mode, counts and, when ok, q_dp_from_sensor, covariance, residual and sigmas (else
// the identity quaternion and zeros). Sets sensor_id, frame_seq and utc from the arguments.
msg::SensorAttitude SensorAttitudeMsg(SensorId sensor, std::uint64_t frame_seq, std::int64_t utc_unix_ns,
                                      const FrameSolution& solution);
// The identified stars the attitude used (rejected ones left out); weight = 1 / sigma^2.
msg::StarObservations StarObservationsMsg(SensorId sensor, std::uint64_t frame_seq, std::int64_t utc_unix_ns,
                                          double exposure_s, const FrameSolution& solution);
// A ship attitude (R_dp_from_deck and its covariance in deck axes, rad^2).
msg::ShipAttitude ShipAttitudeMsg(std::uint32_t source_id, std::int64_t utc_unix_ns, const Mat3& R_dp_from_deck,
                                  const Mat3& covariance_deck, msg::SolutionStatus status);

// --- fusion ------------------------------------------------------------------------------
// The fusion input of one head's frame: sigma_rad = 1 / sqrt(weight) (a weight <= 0 or not
// finite: that star is left out).
HeadFrame HeadFrameFromMsg(const msg::StarObservations& m);
// fused -> SOLUTION_OK, single -> SOLUTION_DEGRADED, invalid -> SOLUTION_NO_SOLUTION.
msg::SolutionStatus SolutionStatusFromFusion(FusionStatus status);
// Its inverse for a recorded fused attitude: SOLUTION_OK fused, SOLUTION_DEGRADED single, else
// invalid.
FusionStatus FusionStatusFromSolution(msg::SolutionStatus status);
// SOURCE_ID_FUSED, at the epoch; an invalid one has the identity attitude and zeros.
msg::ShipAttitude FusedShipAttitudeMsg(const FusedAttitude& fused);
msg::RadarMountAttitude RadarMountAttitudeMsg(const MountAttitude& mount, std::int64_t utc_unix_ns,
                                              msg::SolutionStatus status);
// An invalid fused attitude's mounts: identity and zeros, SOLUTION_NO_SOLUTION.
msg::RadarMountAttitude InvalidRadarMountAttitudeMsg(std::uint32_t mount_id, std::int64_t utc_unix_ns);
msg::HeadAlignment HeadAlignmentMsg(const HeadPairAlignment& pair);
AngularRateSample AngularRateFromMsg(const msg::AngularRate& m);
msg::AngularRate AngularRateMsg(std::uint32_t source_id, const AngularRateSample& rate);

// --- installation calibration ------------------------------------------------------------
msg::RefractionModel RefractionModelMsg(RefractionModel model);
RefractionModel RefractionModelFromMsg(msg::RefractionModel model);
msg::InstallationCalibration CalibrationMsg(const InstallationCalibration& calibration, std::int64_t computed_utc_unix_ns);
InstallationCalibration CalibrationFromMsg(const msg::InstallationCalibration& m);

// --- time: int64 ns since 1970-01-01T00:00:00 UTC, POSIX count (no leap seconds) -----------
// std::chrono::system_clock counts the same way on the supported platforms (Linux).
std::int64_t UtcUnixNsFromSystemClock(std::chrono::system_clock::time_point t);
std::chrono::system_clock::time_point SystemClockFromUtcUnixNs(std::int64_t utc_unix_ns);
std::int64_t NowUtcUnixNs();
// Differences of these counts: SecondsBetween in core/time.hpp.

}  // namespace astrodeck::dds
