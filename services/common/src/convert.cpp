#include "astrodeck/dds/convert.hpp"

#include <cassert>
#include <cstring>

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

void SetImage(const cv::Mat& image, msg::RawImage* m) {
  assert(image.type() == CV_16UC1 || image.type() == CV_8UC1);
  const std::size_t bytes_per_pixel = image.type() == CV_16UC1 ? 2 : 1;
  m->width(static_cast<std::uint32_t>(image.cols));
  m->height(static_cast<std::uint32_t>(image.rows));
  m->encoding(bytes_per_pixel == 2 ? msg::ENCODING_MONO16 : msg::ENCODING_MONO8);
  std::vector<std::uint8_t>& data = m->data();
  data.resize(static_cast<std::size_t>(image.rows) * image.cols * bytes_per_pixel);
  std::uint8_t* out = data.data();
  for (int r = 0; r < image.rows; ++r) {
    if (bytes_per_pixel == 1) {
      std::memcpy(out, image.ptr<std::uint8_t>(r), static_cast<std::size_t>(image.cols));
      out += image.cols;
    } else {
      const std::uint16_t* row = image.ptr<std::uint16_t>(r);
      for (int c = 0; c < image.cols; ++c) {  // little-endian on the wire, whatever the host
        *out++ = static_cast<std::uint8_t>(row[c] & 0xff);
        *out++ = static_cast<std::uint8_t>(row[c] >> 8);
      }
    }
  }
}

cv::Mat ImageFromMsg(const msg::RawImage& m, std::string* error) {
  const bool mono16 = m.encoding() == msg::ENCODING_MONO16;
  if (!mono16 && m.encoding() != msg::ENCODING_MONO8) {
    if (error != nullptr) *error = "unknown encoding " + std::to_string(static_cast<int>(m.encoding()));
    return {};
  }
  const std::size_t bytes_per_pixel = mono16 ? 2 : 1;
  if (m.width() == 0 || m.height() == 0 || m.width() > 65536 || m.height() > 65536 ||
      m.data().size() != static_cast<std::size_t>(m.width()) * m.height() * bytes_per_pixel) {
    if (error != nullptr) {
      *error = "image " + std::to_string(m.width()) + " x " + std::to_string(m.height()) + " with " +
               std::to_string(m.data().size()) + " bytes of data is inconsistent";
    }
    return {};
  }
  cv::Mat image(static_cast<int>(m.height()), static_cast<int>(m.width()), mono16 ? CV_16UC1 : CV_8UC1);
  const std::uint8_t* in = m.data().data();
  for (int r = 0; r < image.rows; ++r) {
    if (!mono16) {
      std::memcpy(image.ptr<std::uint8_t>(r), in, static_cast<std::size_t>(image.cols));
      in += image.cols;
    } else {
      std::uint16_t* row = image.ptr<std::uint16_t>(r);
      for (int c = 0; c < image.cols; ++c, in += 2) {
        row[c] = static_cast<std::uint16_t>(in[0] | (in[1] << 8));
      }
    }
  }
  return image;
}

}  // namespace astrodeck::dds
