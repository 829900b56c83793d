#include "astrodeck/dds/convert.hpp"

#include <algorithm>

#include <cassert>
#include <cmath>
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

SiteConfig SiteFromMsg(const msg::ShipPosition& m) {
  SiteConfig site;
  site.latitude_deg = m.latitude_deg();
  site.longitude_deg = m.longitude_deg();
  site.height_m = m.height_m();
  return site;
}

msg::ShipPosition ShipPositionMsg(std::uint32_t source_id, std::int64_t utc_unix_ns, const SiteConfig& site,
                                  const Vec3& velocity_neu_mps) {
  msg::ShipPosition m;
  m.source_id(source_id);
  m.utc_unix_ns(utc_unix_ns);
  m.latitude_deg(site.latitude_deg);
  m.longitude_deg(site.longitude_deg);
  m.height_m(site.height_m);
  m.velocity_north_mps(velocity_neu_mps.x());
  m.velocity_east_mps(velocity_neu_mps.y());
  m.velocity_up_mps(velocity_neu_mps.z());
  return m;
}

WeatherConfig WeatherFromMsg(const msg::Weather& m, const WeatherConfig& defaults) {
  WeatherConfig weather = defaults;
  weather.temperature_c = m.temperature_c();
  weather.pressure_hpa = m.pressure_hpa();
  weather.relative_humidity = m.relative_humidity();
  return weather;
}

msg::Weather WeatherMsg(std::uint32_t station_id, std::int64_t utc_unix_ns, const WeatherConfig& weather) {
  msg::Weather m;
  m.station_id(station_id);
  m.utc_unix_ns(utc_unix_ns);
  m.temperature_c(weather.temperature_c);
  m.pressure_hpa(weather.pressure_hpa);
  m.relative_humidity(weather.relative_humidity);
  return m;
}

msg::EarthOrientationSeries EarthOrientationSeriesMsg(std::uint32_t source_id, std::int64_t utc_unix_ns,
                                                      const EarthOrientationSeries& series) {
  msg::EarthOrientationSeries m;
  m.source_id(source_id);
  m.utc_unix_ns(utc_unix_ns);
  const std::vector<EarthOrientationDay>& days = series.days();
  const std::size_t first = days.size() > kMaxEarthOrientationDays ? days.size() - kMaxEarthOrientationDays : 0;
  std::vector<msg::EarthOrientationDay> wire;
  wire.reserve(days.size() - first);
  for (std::size_t i = first; i < days.size(); ++i) {
    msg::EarthOrientationDay day;
    day.mjd_utc(days[i].mjd_utc);
    day.xp_arcsec(days[i].values.xp_arcsec);
    day.yp_arcsec(days[i].values.yp_arcsec);
    day.dut1_s(days[i].values.dut1_s);
    day.predicted(days[i].predicted);
    wire.push_back(day);
  }
  m.days(std::move(wire));
  return m;
}

EarthOrientationSeries EarthOrientationSeriesFromMsg(const msg::EarthOrientationSeries& m, std::string* why) {
  std::vector<EarthOrientationDay> days;
  days.reserve(m.days().size());
  for (const msg::EarthOrientationDay& day : m.days()) {
    EarthOrientationDay out;
    out.mjd_utc = day.mjd_utc();
    out.values = {day.dut1_s(), day.xp_arcsec(), day.yp_arcsec()};
    out.predicted = day.predicted();
    days.push_back(out);
  }
  return EarthOrientationSeries::Make(std::move(days), why);
}

msg::ReferenceAttitude ReferenceAttitudeMsg(std::uint32_t reference_id, std::int64_t utc_unix_ns,
                                            const ShipAttitudeAngles& angles) {
  msg::ReferenceAttitude m;
  m.reference_id(reference_id);
  m.utc_unix_ns(utc_unix_ns);
  SetAngles(angles, &m);
  return m;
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

// --- pipeline results ------------------------------------------------------------------

msg::AttitudeStatus AttitudeStatusFromFrame(FrameStatus status) {
  switch (status) {
    case FrameStatus::kOk: return msg::ATTITUDE_OK;
    case FrameStatus::kBadImage: return msg::ATTITUDE_BAD_IMAGE;
    case FrameStatus::kBadConditions: return msg::ATTITUDE_BAD_CONDITIONS;
    case FrameStatus::kTooFewStars: return msg::ATTITUDE_TOO_FEW_STARS;
    case FrameStatus::kNoMatch: return msg::ATTITUDE_NO_MATCH;
    case FrameStatus::kAmbiguous: return msg::ATTITUDE_NO_MATCH;
    case FrameStatus::kDegenerateGeometry: return msg::ATTITUDE_DEGENERATE_GEOMETRY;
    case FrameStatus::kNoConvergence: return msg::ATTITUDE_NO_CONVERGENCE;
    case FrameStatus::kHighResidual: return msg::ATTITUDE_HIGH_RESIDUAL;
  }
  return msg::ATTITUDE_UNKNOWN;
}

const char* AttitudeStatusName(msg::AttitudeStatus status) {
  switch (status) {
    case msg::ATTITUDE_OK: return FrameStatusName(FrameStatus::kOk);
    case msg::ATTITUDE_BAD_IMAGE: return FrameStatusName(FrameStatus::kBadImage);
    case msg::ATTITUDE_BAD_CONDITIONS: return FrameStatusName(FrameStatus::kBadConditions);
    case msg::ATTITUDE_TOO_FEW_STARS: return FrameStatusName(FrameStatus::kTooFewStars);
    case msg::ATTITUDE_NO_MATCH: return FrameStatusName(FrameStatus::kNoMatch);
    case msg::ATTITUDE_DEGENERATE_GEOMETRY: return FrameStatusName(FrameStatus::kDegenerateGeometry);
    case msg::ATTITUDE_NO_CONVERGENCE: return FrameStatusName(FrameStatus::kNoConvergence);
    case msg::ATTITUDE_HIGH_RESIDUAL: return FrameStatusName(FrameStatus::kHighResidual);
    case msg::ATTITUDE_DEGRADED: return "degraded";
    case msg::ATTITUDE_UNKNOWN: break;
  }
  return "unknown";
}

msg::AttitudeMode AttitudeModeFromIdentification(IdentificationMode mode) {
  return mode == IdentificationMode::kTracking ? msg::MODE_TRACKING : msg::MODE_LOST_IN_SPACE;
}

msg::SensorAttitude SensorAttitudeMsg(SensorId sensor, std::uint64_t frame_seq, std::int64_t utc_unix_ns,
                                      const FrameSolution& solution) {
  msg::SensorAttitude m;
  m.sensor_id(static_cast<std::uint32_t>(sensor));
  m.frame_seq(frame_seq);
  m.utc_unix_ns(utc_unix_ns);
  m.status(AttitudeStatusFromFrame(solution.status));
  m.mode(AttitudeModeFromIdentification(solution.mode));
  m.detected(static_cast<std::uint32_t>(std::max(solution.detected, 0)));
  m.identified(static_cast<std::uint32_t>(std::max(solution.used, 0)));
  m.q_dp_from_sensor(MsgFromQuat(Quat::Identity()));
  if (solution.ok()) {
    const AttitudeEstimate& estimate = *solution.attitude.estimate;
    m.q_dp_from_sensor(MsgFromQuat(estimate.q_ref_from_sensor));  // the pipeline's reference is DP
    m.covariance_sensor(RowMajorFromMat3(estimate.covariance_sensor));
    m.residual_rms_arcsec(solution.attitude.diagnostics.residual_rms_arcsec);
    m.sigma_cross_arcsec(estimate.sigma_cross_arcsec);
    m.sigma_roll_arcsec(estimate.sigma_roll_arcsec);
  }
  return m;
}

msg::StarObservations StarObservationsMsg(SensorId sensor, std::uint64_t frame_seq, std::int64_t utc_unix_ns,
                                          double exposure_s, const FrameSolution& solution) {
  msg::StarObservations m;
  m.sensor_id(static_cast<std::uint32_t>(sensor));
  m.frame_seq(frame_seq);
  m.utc_unix_ns(utc_unix_ns);
  m.exposure_s(exposure_s);
  for (const ObservedStar& star : solution.stars) {
    if (star.rejected) continue;
    msg::StarObservation o;
    o.catalog_id(star.hip);
    o.w_sensor(ArrayFromVec3(star.w_sensor));
    o.v_dp(ArrayFromVec3(star.v_dp));
    o.weight(1.0 / (star.sigma_rad * star.sigma_rad));
    if (star.sigma_along_rad > 0.0) {
      o.along_sensor(ArrayFromVec3(star.along_sensor));
      o.along_weight(1.0 / (star.sigma_along_rad * star.sigma_along_rad));
    }
    o.column_px(star.centroid.col_px);
    o.row_px(star.centroid.row_px);
    o.magnitude(star.v_mag);
    o.refraction_arcsec(star.refraction_rad / kArcsecToRad);
    m.stars().push_back(o);
  }
  return m;
}

msg::ShipAttitude ShipAttitudeMsg(std::uint32_t source_id, std::int64_t utc_unix_ns, const Mat3& R_dp_from_deck,
                                  const Mat3& covariance_deck, msg::SolutionStatus status) {
  msg::ShipAttitude m;
  m.source_id(source_id);
  m.utc_unix_ns(utc_unix_ns);
  m.q_dp_from_deck(MsgFromQuat(Quat(R_dp_from_deck)));
  SetAngles(ShipAttitudeFromMatrix(R_dp_from_deck), &m);
  m.covariance_deck(RowMajorFromMat3(covariance_deck));
  m.status(status);
  return m;
}

// --- installation calibration ------------------------------------------------------------

msg::RefractionModel RefractionModelMsg(RefractionModel model) {
  switch (model) {
    case RefractionModel::kNone: return msg::REFRACTION_NONE;
    case RefractionModel::kPaper: return msg::REFRACTION_PAPER;
    case RefractionModel::kErfa: return msg::REFRACTION_ERFA;
  }
  return msg::REFRACTION_ERFA;
}

RefractionModel RefractionModelFromMsg(msg::RefractionModel model) {
  switch (model) {
    case msg::REFRACTION_NONE: return RefractionModel::kNone;
    case msg::REFRACTION_PAPER: return RefractionModel::kPaper;
    case msg::REFRACTION_ERFA: return RefractionModel::kErfa;
  }
  return RefractionModel::kErfa;
}

msg::InstallationCalibration CalibrationMsg(const InstallationCalibration& c, std::int64_t computed_utc_unix_ns) {
  msg::InstallationCalibration m;
  m.sensor_id(static_cast<std::uint32_t>(c.sensor));
  m.R_deck_from_sensor(RowMajorFromMat3(c.R_deck_from_sensor));
  SetAngles(c.angles, &m);
  m.std_arcsec({c.std_arcsec.azimuth, c.std_arcsec.elevation, c.std_arcsec.roll});
  m.sigma_arcsec({c.sigma_arcsec.azimuth, c.sigma_arcsec.elevation, c.sigma_arcsec.roll});
  m.covariance_sensor(RowMajorFromMat3(c.covariance_sensor));
  m.frames_used(static_cast<std::uint32_t>(std::max(c.frames_used, 0)));
  m.frames_rejected(static_cast<std::uint32_t>(std::max(c.frames_rejected, 0)));
  m.stars_used(static_cast<std::uint32_t>(std::max(c.stars_used, 0)));
  m.effective_frames({c.effective_frames.azimuth, c.effective_frames.elevation, c.effective_frames.roll});
  m.span_start_utc_unix_ns(UnixNsFromUtc(c.first_utc));
  m.span_end_utc_unix_ns(UnixNsFromUtc(c.last_utc));
  m.computed_utc_unix_ns(computed_utc_unix_ns);
  m.refraction_model(RefractionModelMsg(c.refraction_model));
  SetReferenceAngles(c.reference_attitude, &m);
  m.reference_sigma_heading_arcsec(c.reference_sigma_heading_arcsec);
  m.reference_sigma_level_arcsec(c.reference_sigma_level_arcsec);
  return m;
}

InstallationCalibration CalibrationFromMsg(const msg::InstallationCalibration& m) {
  InstallationCalibration c;
  c.sensor = static_cast<SensorId>(m.sensor_id());
  c.R_deck_from_sensor = Mat3FromRowMajor(m.R_deck_from_sensor());
  c.angles = InstallationAnglesFromMsg(m);
  c.std_arcsec = {m.std_arcsec()[0], m.std_arcsec()[1], m.std_arcsec()[2]};
  c.sigma_arcsec = {m.sigma_arcsec()[0], m.sigma_arcsec()[1], m.sigma_arcsec()[2]};
  c.covariance_sensor = Mat3FromRowMajor(m.covariance_sensor());
  c.frames_used = static_cast<int>(m.frames_used());
  c.frames_rejected = static_cast<int>(m.frames_rejected());
  c.stars_used = static_cast<int>(m.stars_used());
  c.effective_frames = {m.effective_frames()[0], m.effective_frames()[1], m.effective_frames()[2]};
  c.first_utc = UtcFromUnixNs(m.span_start_utc_unix_ns());
  c.last_utc = UtcFromUnixNs(m.span_end_utc_unix_ns());
  c.refraction_model = RefractionModelFromMsg(m.refraction_model());
  c.reference_attitude = ReferenceAnglesFromMsg(m);
  c.reference_sigma_heading_arcsec = m.reference_sigma_heading_arcsec();
  c.reference_sigma_level_arcsec = m.reference_sigma_level_arcsec();
  return c;
}

// --- fusion ------------------------------------------------------------------------------

HeadFrame HeadFrameFromMsg(const msg::StarObservations& m) {
  HeadFrame frame;
  frame.head = static_cast<SensorId>(m.sensor_id());
  frame.utc_unix_ns = m.utc_unix_ns();
  frame.exposure_s = std::isfinite(m.exposure_s()) && m.exposure_s() > 0.0 ? m.exposure_s() : 0.0;
  for (const msg::StarObservation& o : m.stars()) {
    if (!(o.weight() > 0.0) || !std::isfinite(o.weight())) continue;
    const Vec3 w = Vec3FromArray(o.w_sensor());
    const Vec3 v = Vec3FromArray(o.v_dp());
    if (!(std::fabs(w.norm() - 1.0) < 1e-6 && std::fabs(v.norm() - 1.0) < 1e-6)) continue;  // not unit vectors
    FusionStar star{o.catalog_id(), w, v, 1.0 / std::sqrt(o.weight())};
    if (o.along_weight() != 0.0) {
      // A trail: its direction must be a unit tangent and its weight no larger than across.
      const Vec3 along = Vec3FromArray(o.along_sensor());
      const bool valid = std::isfinite(o.along_weight()) && o.along_weight() > 0.0 && o.along_weight() <= o.weight() &&
                         std::fabs(along.norm() - 1.0) < 1e-6 && std::fabs(along.dot(w)) < 1e-6;
      if (!valid) continue;
      star.along_sensor = along;
      star.sigma_along_rad = 1.0 / std::sqrt(o.along_weight());
    }
    frame.stars.push_back(star);
  }
  return frame;
}

FusionStatus FusionStatusFromSolution(msg::SolutionStatus status) {
  switch (status) {
    case msg::SOLUTION_OK: return FusionStatus::kFused;
    case msg::SOLUTION_DEGRADED: return FusionStatus::kSingle;
    default: return FusionStatus::kInvalid;
  }
}

msg::SolutionStatus SolutionStatusFromFusion(FusionStatus status) {
  switch (status) {
    case FusionStatus::kFused: return msg::SOLUTION_OK;
    case FusionStatus::kSingle: return msg::SOLUTION_DEGRADED;
    case FusionStatus::kInvalid: return msg::SOLUTION_NO_SOLUTION;
  }
  return msg::SOLUTION_NO_SOLUTION;
}

msg::ShipAttitude FusedShipAttitudeMsg(const FusedAttitude& fused) {
  const bool valid = fused.valid();
  msg::ShipAttitude m = ShipAttitudeMsg(msg::SOURCE_ID_FUSED, fused.epoch_unix_ns,
                                        valid ? fused.R_dp_from_deck : Mat3::Identity(),
                                        valid ? fused.covariance_deck : Mat3::Zero(), SolutionStatusFromFusion(fused.status));
  if (!valid) SetAngles(ShipAttitudeAngles{}, &m);
  std::uint32_t mask = 0;
  for (const HeadContribution& head : fused.heads) {
    if (head.used) mask |= 1u << (static_cast<std::uint32_t>(head.head) - 1);
  }
  m.heads_used_mask(mask);
  m.stars_used(static_cast<std::uint32_t>(std::max(fused.stars_used, 0)));
  return m;
}

msg::RadarMountAttitude RadarMountAttitudeMsg(const MountAttitude& mount, std::int64_t utc_unix_ns,
                                              msg::SolutionStatus status) {
  msg::RadarMountAttitude m;
  m.mount_id(mount.mount_id);
  m.utc_unix_ns(utc_unix_ns);
  m.q_dp_from_mount(MsgFromQuat(mount.q_dp_from_mount));
  SetAngles(mount.angles, &m);
  m.covariance_mount(RowMajorFromMat3(mount.covariance_mount));
  m.status(status);
  return m;
}

msg::RadarMountAttitude InvalidRadarMountAttitudeMsg(std::uint32_t mount_id, std::int64_t utc_unix_ns) {
  MountAttitude mount;
  mount.mount_id = mount_id;
  return RadarMountAttitudeMsg(mount, utc_unix_ns, msg::SOLUTION_NO_SOLUTION);
}

msg::HeadAlignment HeadAlignmentMsg(const HeadPairAlignment& pair) {
  msg::HeadAlignment m;
  m.first_sensor_id(static_cast<std::uint32_t>(pair.first));
  m.second_sensor_id(static_cast<std::uint32_t>(pair.second));
  m.utc_unix_ns(pair.updated_unix_ns);
  m.epochs(static_cast<std::uint32_t>(std::max(pair.epochs, 0)));
  m.misalignment_arcsec(ArrayFromVec3(pair.mean_rad * kRadToArcsec));
  m.sigma_arcsec(ArrayFromVec3(pair.sigma_rad * kRadToArcsec));
  m.angle_arcsec(pair.angle_arcsec);
  m.alarm(pair.alarm);
  return m;
}

AngularRateSample AngularRateFromMsg(const msg::AngularRate& m) {
  AngularRateSample rate;
  rate.utc_unix_ns = m.utc_unix_ns();
  rate.omega_deck = Vec3FromArray(m.omega_deck_rad_s());
  rate.covariance_deck = m.sigma_rad_s() * m.sigma_rad_s() * Mat3::Identity();
  return rate;
}

msg::AngularRate AngularRateMsg(std::uint32_t source_id, const AngularRateSample& rate) {
  msg::AngularRate m;
  m.source_id(source_id);
  m.utc_unix_ns(rate.utc_unix_ns);
  m.omega_deck_rad_s(ArrayFromVec3(rate.omega_deck));
  m.sigma_rad_s(std::sqrt(std::max(rate.covariance_deck(0, 0), 0.0)));
  return m;
}

}  // namespace astrodeck::dds
