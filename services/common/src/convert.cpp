#include "astrodeck/dds/convert.hpp"

namespace astrodeck::dds {

msg::Quaternion MsgFromQuat(const Quat& q) {
  msg::Quaternion m;
  m.w(q.w());
  m.x(q.x());
  m.y(q.y());
  m.z(q.z());
  return m;
}

Quat QuatFromMsg(const msg::Quaternion& q) {
  return Quat(q.w(), q.x(), q.y(), q.z());  // Eigen's constructor takes w first
}

std::array<double, 9> RowMajorFromMat3(const Mat3& m) {
  std::array<double, 9> a{};
  for (int r = 0; r < 3; ++r) {
    for (int c = 0; c < 3; ++c) a[static_cast<std::size_t>(3 * r + c)] = m(r, c);
  }
  return a;
}

Mat3 Mat3FromRowMajor(const std::array<double, 9>& a) {
  Mat3 m;
  for (int r = 0; r < 3; ++r) {
    for (int c = 0; c < 3; ++c) m(r, c) = a[static_cast<std::size_t>(3 * r + c)];
  }
  return m;
}

std::array<double, 3> ArrayFromVec3(const Vec3& v) { return {v.x(), v.y(), v.z()}; }

Vec3 Vec3FromArray(const std::array<double, 3>& a) { return Vec3(a[0], a[1], a[2]); }

namespace {

// Every heading/pitch/roll message has the same three accessors.
template <typename Msg>
ShipAttitudeAngles HeadingPitchRollFromMsg(const Msg& m) {
  ShipAttitudeAngles a;
  a.heading_rad = m.heading_deg() * kDegToRad;
  a.pitch_rad = m.pitch_deg() * kDegToRad;
  a.roll_rad = m.roll_deg() * kDegToRad;
  return a;
}

template <typename Msg>
void SetHeadingPitchRoll(const ShipAttitudeAngles& a, Msg* m) {
  m->heading_deg(a.heading_rad * kRadToDeg);
  m->pitch_deg(a.pitch_rad * kRadToDeg);
  m->roll_deg(a.roll_rad * kRadToDeg);
}

}  // namespace

ShipAttitudeAngles ShipAttitudeAnglesFromMsg(const msg::ShipAttitude& m) {
  return HeadingPitchRollFromMsg(m);
}
void SetAngles(const ShipAttitudeAngles& angles, msg::ShipAttitude* m) {
  SetHeadingPitchRoll(angles, m);
}

ShipAttitudeAngles ShipAttitudeAnglesFromMsg(const msg::ReferenceAttitude& m) {
  return HeadingPitchRollFromMsg(m);
}
void SetAngles(const ShipAttitudeAngles& angles, msg::ReferenceAttitude* m) {
  SetHeadingPitchRoll(angles, m);
}

ShipAttitudeAngles MountAttitudeAnglesFromMsg(const msg::RadarMountAttitude& m) {
  return HeadingPitchRollFromMsg(m);
}
void SetAngles(const ShipAttitudeAngles& angles, msg::RadarMountAttitude* m) {
  SetHeadingPitchRoll(angles, m);
}

ShipAttitudeAngles ReferenceAnglesFromMsg(const msg::InstallationCalibration& m) {
  ShipAttitudeAngles a;
  a.heading_rad = m.reference_heading_deg() * kDegToRad;
  a.pitch_rad = m.reference_pitch_deg() * kDegToRad;
  a.roll_rad = m.reference_roll_deg() * kDegToRad;
  return a;
}
void SetReferenceAngles(const ShipAttitudeAngles& angles, msg::InstallationCalibration* m) {
  m->reference_heading_deg(angles.heading_rad * kRadToDeg);
  m->reference_pitch_deg(angles.pitch_rad * kRadToDeg);
  m->reference_roll_deg(angles.roll_rad * kRadToDeg);
}

InstallationAngles InstallationAnglesFromMsg(const msg::InstallationCalibration& m) {
  InstallationAngles a;
  a.azimuth_rad = m.azimuth_deg() * kDegToRad;
  a.elevation_rad = m.elevation_deg() * kDegToRad;
  a.roll_rad = m.roll_deg() * kDegToRad;
  return a;
}
void SetAngles(const InstallationAngles& angles, msg::InstallationCalibration* m) {
  m->azimuth_deg(angles.azimuth_rad * kRadToDeg);
  m->elevation_deg(angles.elevation_rad * kRadToDeg);
  m->roll_deg(angles.roll_rad * kRadToDeg);
}

std::int64_t UtcUnixNsFromSystemClock(std::chrono::system_clock::time_point t) {
  return std::chrono::duration_cast<std::chrono::nanoseconds>(t.time_since_epoch()).count();
}

std::chrono::system_clock::time_point SystemClockFromUtcUnixNs(std::int64_t utc_unix_ns) {
  return std::chrono::system_clock::time_point(
      std::chrono::duration_cast<std::chrono::system_clock::duration>(
          std::chrono::nanoseconds(utc_unix_ns)));
}

std::int64_t NowUtcUnixNs() { return UtcUnixNsFromSystemClock(std::chrono::system_clock::now()); }

double SecondsBetween(std::int64_t earlier_utc_unix_ns, std::int64_t later_utc_unix_ns) {
  // Difference in integers first: converting each ~1.7e18 ns value to double would lose
  // ~256 ns each.
  return static_cast<double>(later_utc_unix_ns - earlier_utc_unix_ns) * 1e-9;
}

}  // namespace astrodeck::dds
