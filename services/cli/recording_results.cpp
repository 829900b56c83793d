#include "recording_results.hpp"

#include <algorithm>
#include <cmath>
#include <cstring>

#include "astrodeck/core/format.hpp"
#include "astrodeck/dds/cdr.hpp"
#include "astrodeck/dds/convert.hpp"
#include "astrodeck/dds/topics.hpp"
#include "astrodeck/mcap/mcap.hpp"

namespace astrodeck::cli {
namespace {

io::ConfigError FileError(const std::string& path, const std::string& problem) {
  io::ConfigError e;
  e.file = path;
  e.problem = problem;
  return e;
}

bool IsHead(std::uint32_t id) { return id >= 1 && id <= kMaxSensorHeads; }

std::string HeadsText(std::uint32_t mask) {
  std::string text;
  for (std::uint32_t id = 1; id <= kMaxSensorHeads; ++id) {
    if ((mask & (1u << (id - 1))) == 0) continue;
    if (!text.empty()) text += "+";
    text += SensorIdName(static_cast<SensorId>(id));
  }
  return text;
}

template <typename Msg>
bool Decode(const mcap::Message& message, Msg* out, std::uint64_t* undecoded) {
  if (dds::FromCdr(message.data, out)) return true;
  ++*undecoded;
  return false;
}

}  // namespace

io::Loaded<RecordingResults> ReadRecordingResults(const std::string& path) {
  io::Loaded<RecordingResults> loaded;
  RecordingResults& r = loaded.value;
  std::string error;
  std::unique_ptr<mcap::Reader> reader = mcap::Reader::Open(path, &error);
  if (reader == nullptr) {
    loaded.errors.push_back(FileError(path, error));
    return loaded;
  }
  // Ship attitudes of single heads by (head, utc), attached to that head's frame afterwards.
  std::map<std::pair<SensorId, std::int64_t>, ShipAttitudeAngles> single;
  std::map<SensorId, std::vector<std::pair<std::int64_t, io::SolveRow>>> frames;
  std::vector<std::pair<std::int64_t, io::FusedRow>> fused;
  std::vector<msg::ShipPosition> positions;
  std::vector<msg::Weather> weather;
  std::uint64_t relevant = 0;
  const bool read = reader->ReadAll(
      [&](const mcap::Channel& channel, const mcap::Message& message) {
        ++r.messages;
        const std::string& topic = channel.topic;
        if (topic == dds::topics::kSensorAttitude.name) {
          msg::SensorAttitude m;
          if (!Decode(message, &m, &r.undecoded) || !IsHead(m.sensor_id())) return true;
          io::SolveRow row;
          row.utc = UtcFromUnixNs(m.utc_unix_ns());
          row.status = dds::AttitudeStatusName(m.status());
          row.detected = static_cast<int>(m.detected());
          row.identified = static_cast<int>(m.identified());
          if (m.status() == msg::ATTITUDE_OK) row.residual_rms_arcsec = m.residual_rms_arcsec();
          frames[static_cast<SensorId>(m.sensor_id())].emplace_back(m.utc_unix_ns(), row);
          ++relevant;
        } else if (topic == dds::topics::kShipAttitude.name) {
          msg::ShipAttitude m;
          if (!Decode(message, &m, &r.undecoded)) return true;
          ++relevant;
          if (m.source_id() == msg::SOURCE_ID_FUSED) {
            io::FusedRow row;
            row.utc = UtcFromUnixNs(m.utc_unix_ns());
            const FusionStatus status = dds::FusionStatusFromSolution(m.status());
            row.status = FusionStatusName(status);
            row.sources = HeadsText(m.heads_used_mask());
            row.stars = static_cast<int>(m.stars_used());
            if (status != FusionStatus::kInvalid) {
              row.ship = dds::ShipAttitudeAnglesFromMsg(m);
              const Vec3 sigma = EulerAngleSigmas(DpFromDeck(*row.ship), dds::Mat3FromRowMajor(m.covariance_deck())) *
                                 kRadToArcsec;
              row.sigma_arcsec = {sigma.x(), sigma.y(), sigma.z()};
            }
            fused.emplace_back(m.utc_unix_ns(), row);
          } else if (IsHead(m.source_id()) && m.status() != msg::SOLUTION_NO_SOLUTION) {
            single[{static_cast<SensorId>(m.source_id()), m.utc_unix_ns()}] = dds::ShipAttitudeAnglesFromMsg(m);
          }
        } else if (topic == dds::topics::kHeadAlignment.name) {
          msg::HeadAlignment m;
          if (!Decode(message, &m, &r.undecoded) || !IsHead(m.first_sensor_id()) || !IsHead(m.second_sensor_id())) {
            return true;
          }
          io::AlignmentRow row;
          row.utc = UtcFromUnixNs(m.utc_unix_ns());
          row.pair = std::string(SensorIdName(static_cast<SensorId>(m.first_sensor_id()))) + "-" +
                     SensorIdName(static_cast<SensorId>(m.second_sensor_id()));
          row.angle_arcsec = m.angle_arcsec();
          const auto& s = m.sigma_arcsec();
          row.sigma_arcsec = std::sqrt(s[0] * s[0] + s[1] * s[1] + s[2] * s[2]);
          row.alarm = m.alarm();
          r.alignment.push_back(row);
          ++relevant;
        } else if (topic == dds::topics::kInstallationCalibration.name) {
          msg::InstallationCalibration m;
          if (!Decode(message, &m, &r.undecoded) || !IsHead(m.sensor_id())) return true;
          const InstallationCalibration c = dds::CalibrationFromMsg(m);
          if (c.Check().empty()) r.calibrations[c.sensor] = c;
          ++relevant;
        } else if (topic == dds::topics::kShipPosition.name) {
          msg::ShipPosition m;
          if (Decode(message, &m, &r.undecoded)) positions.push_back(m);
        } else if (topic == dds::topics::kWeather.name) {
          msg::Weather m;
          if (Decode(message, &m, &r.undecoded)) weather.push_back(m);
        }
        return true;
      },
      &error);
  if (!read) {
    loaded.errors.push_back(FileError(path, error));
    return loaded;
  }
  if (relevant == 0) {
    loaded.errors.push_back(FileError(path, "no SensorAttitude, ShipAttitude, HeadAlignment or InstallationCalibration "
                                            "message in the recording (" + std::to_string(r.messages) + " messages)"));
    return loaded;
  }
  auto by_time = [](const auto& a, const auto& b) { return a.first < b.first; };
  for (auto& [head, list] : frames) {
    std::stable_sort(list.begin(), list.end(), by_time);
    std::vector<io::SolveRow>& rows = r.solves[head];
    for (auto& [ns, row] : list) {
      const auto ship = single.find({head, ns});
      if (ship != single.end()) row.ship = ship->second;
      rows.push_back(row);
    }
  }
  std::stable_sort(fused.begin(), fused.end(), by_time);
  for (auto& [ns, row] : fused) r.fused.push_back(row);
  std::stable_sort(r.alignment.begin(), r.alignment.end(),
                   [](const io::AlignmentRow& a, const io::AlignmentRow& b) { return UnixNsFromUtc(a.utc) < UnixNsFromUtc(b.utc); });
  r.inputs.push_back({"recording", path + " (" + std::to_string(r.messages) + " messages" +
                                       (r.undecoded > 0 ? ", " + std::to_string(r.undecoded) + " not decoded" : "") + ")"});
  if (!positions.empty()) {
    const SiteConfig first = dds::SiteFromMsg(positions.front()), last = dds::SiteFromMsg(positions.back());
    r.inputs.push_back({"ship position (recorded)", "latitude " + FormatFixed(first.latitude_deg, 5) + " to " +
                                                        FormatFixed(last.latitude_deg, 5) + " deg, longitude " +
                                                        FormatFixed(first.longitude_deg, 5) + " to " +
                                                        FormatFixed(last.longitude_deg, 5) + " deg, " +
                                                        std::to_string(positions.size()) + " samples"});
  }
  if (!weather.empty()) {
    const WeatherConfig w = dds::WeatherFromMsg(weather.back(), {});
    r.inputs.push_back({"weather (recorded, last)", FormatFixed(w.temperature_c, 1) + " C, " + FormatFixed(w.pressure_hpa, 1) +
                                                        " hPa, humidity " + FormatFixed(w.relative_humidity, 2) + ", " +
                                                        std::to_string(weather.size()) + " samples"});
  }
  return loaded;
}

}  // namespace astrodeck::cli
