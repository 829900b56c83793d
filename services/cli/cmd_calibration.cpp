// astrodeck calibration start|stop|abort|accept|reject --sensor A1: the operator's
// dock-calibration commands to a running astrodeck-sensor (CalibrationCommand topic).
//
// The addressed service is found by its ServiceStatus, and only what its own participant
// published is reported: a status whose actual writer is not the participant it announces is
// a spoof, two participants claiming one sensor is an error, and a calibration from any other
// writer is ignored with a warning (issue 15: a fake InstallationCalibration once reached this
// tool). With stop, waits for the service's new calibration (active, or a candidate that moved
// beyond the service's candidate_threshold_arcsec) and prints it; with accept, for the
// candidate to become the active calibration.
#include <chrono>
#include <cstdio>
#include <optional>
#include <set>
#include <thread>

#include "astrodeck/core/calibration.hpp"
#include "astrodeck/dds/convert.hpp"
#include "astrodeck/dds/participant.hpp"
#include "astrodeck/dds/reader.hpp"
#include "astrodeck/dds/topics.hpp"
#include "astrodeck/dds/writer.hpp"
#include "commands.hpp"

namespace astrodeck::cli {
namespace {

const std::vector<OptionSpec> kOptions = {
    {"sensor", "ID", "addressed sensor: A1 or A2 (required)"},
    {"domain", "N", "DDS domain id (0..232), default 0"},
    {"dds-profile", "NAME", "participant profile, default astrodeck_participant"},
    {"request-id", "N", "echoed in the service's log, default 1"},
    {"timeout", "S", "stop, accept: seconds to wait for the new calibration (1..3600), default 60"},
};

struct Verb {
  const char* name;
  msg::CalibrationCommandKind kind;
};
constexpr Verb kVerbs[] = {{"start", msg::CALIBRATION_START},
                           {"stop", msg::CALIBRATION_STOP},
                           {"abort", msg::CALIBRATION_ABORT},
                           {"accept", msg::CALIBRATION_ACCEPT},
                           {"reject", msg::CALIBRATION_REJECT}};

using CalibrationReader = dds::Reader<msg::InstallationCalibration>;

// The participant of the sensor's service, from its ServiceStatus heartbeats.
std::string FindService(dds::Reader<msg::ServiceStatus>& status, SensorId sensor) {
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(5);
  std::set<std::string> participants;
  while (std::chrono::steady_clock::now() < deadline && participants.empty()) {
    status.WaitForData(std::chrono::milliseconds(200));
    for (const auto& stamped : status.TakeAllStamped()) {
      const msg::ServiceStatus& m = stamped.sample;
      if (m.kind() != msg::SERVICE_KIND_SENSOR || m.sensor_id() != static_cast<std::uint32_t>(sensor)) continue;
      if (m.participant_guid() != stamped.writer_participant) {
        std::fprintf(stderr,
                     "astrodeck calibration: warning: a ServiceStatus for %s announces participant %s but was "
                     "written by %s: ignored\n",
                     SensorIdName(sensor), m.participant_guid().c_str(), stamped.writer_participant.c_str());
        continue;
      }
      participants.insert(stamped.writer_participant);
    }
    // Heartbeats of other claimants arrive within a status period: collect a little longer.
    if (!participants.empty()) {
      std::this_thread::sleep_for(std::chrono::milliseconds(1200));
      for (const auto& stamped : status.TakeAllStamped()) {
        const msg::ServiceStatus& m = stamped.sample;
        if (m.kind() == msg::SERVICE_KIND_SENSOR && m.sensor_id() == static_cast<std::uint32_t>(sensor) &&
            m.participant_guid() == stamped.writer_participant) {
          participants.insert(stamped.writer_participant);
        }
      }
    }
  }
  if (participants.empty()) {
    throw Failure(std::string("no ServiceStatus from a sensor service for ") + SensorIdName(sensor) + " within 5 s");
  }
  if (participants.size() > 1) {
    std::string list;
    for (const std::string& p : participants) list += (list.empty() ? "" : ", ") + p;
    throw Failure(std::string("more than one service claims sensor ") + SensorIdName(sensor) + " (participants " + list +
                  "): stop the one that should not run");
  }
  return *participants.begin();
}

// Takes every calibration of `sensor` the service's participant wrote; warns about others.
std::vector<msg::InstallationCalibration> TakeFromService(CalibrationReader& reader, SensorId sensor,
                                                          const std::string& service) {
  std::vector<msg::InstallationCalibration> out;
  for (auto& stamped : reader.TakeAllStamped()) {
    if (stamped.sample.sensor_id() != static_cast<std::uint32_t>(sensor)) continue;
    if (stamped.writer_participant != service) {
      std::fprintf(stderr,
                   "astrodeck calibration: warning: ignored a calibration for %s on %s from participant %s "
                   "(the %s service is %s)\n",
                   SensorIdName(sensor), reader.topic_name().c_str(), stamped.writer_participant.c_str(),
                   SensorIdName(sensor), service.c_str());
      continue;
    }
    out.push_back(std::move(stamped.sample));
  }
  return out;
}

void PrintCalibration(const char* what, const InstallationCalibration& c) {
  std::printf("%s %s installation: azimuth %.8f deg, elevation %.8f deg, roll %.8f deg\n", SensorIdName(c.sensor), what,
              c.angles.azimuth_rad * kRadToDeg, c.angles.elevation_rad * kRadToDeg, c.angles.roll_rad * kRadToDeg);
  std::printf("  sigma %.3f / %.3f / %.3f arcsec, std %.2f / %.2f / %.2f arcsec, %d frames, %d stars\n",
              c.sigma_arcsec.azimuth, c.sigma_arcsec.elevation, c.sigma_arcsec.roll, c.std_arcsec.azimuth,
              c.std_arcsec.elevation, c.std_arcsec.roll, c.frames_used, c.stars_used);
}

}  // namespace

int RunCalibration(const std::vector<std::string>& argv) {
  const ParsedArgs args("calibration", kOptions, argv);
  if (args.help()) {
    std::printf(
        "usage: astrodeck calibration start|stop|abort|accept|reject --sensor A1|A2 [--domain N]\n\n"
        "start: the sensor service begins accumulating dock frames; stop: it solves, saves and\n"
        "publishes the installation calibration (printed here); abort: it discards them.\n"
        "A calibration that moved more than the service's candidate_threshold_arcsec from the\n"
        "active one waits as a candidate: accept makes it the active one, reject discards it.\n\n%s",
        FormatOptions(kOptions).c_str());
    return 0;
  }
  if (args.positionals().size() != 1) throw UsageError("calibration: expected one of start, stop, abort, accept, reject");
  const std::string& verb = args.positionals()[0];
  std::optional<msg::CalibrationCommandKind> kind;
  for (const Verb& v : kVerbs) {
    if (verb == v.name) kind = v.kind;
  }
  if (!kind) throw UsageError("calibration: '" + verb + "' is not one of start, stop, abort, accept, reject");
  SensorId sensor{};
  const std::string sensor_text = args.Required("sensor");
  if (!ParseSensorId(sensor_text, &sensor)) throw UsageError("calibration: --sensor " + sensor_text + ": " + kSensorIdAllowed);
  dds::ParticipantOptions options;
  options.domain_id = static_cast<std::uint32_t>(args.Integer("domain", 0, 232).value_or(0));
  options.profile = args.Value("dds-profile").value_or(dds::kParticipantProfile);
  options.name = "astrodeck-calibration";
  const double timeout_s = args.Number("timeout", 1, 3600, " s").value_or(60);
  const std::uint32_t request_id = static_cast<std::uint32_t>(args.Integer("request-id", 0, 4294967295LL).value_or(1));
  const dds::Participant participant(options);
  dds::Writer<msg::CalibrationCommand> commands(participant, dds::topics::kCalibrationCommand);
  // The addressed head's own topics only.
  CalibrationReader calibrations(participant, dds::topics::kInstallationCalibration, dds::ForHead{SensorIdName(sensor)});
  CalibrationReader candidates(participant, dds::topics::kCalibrationCandidate, dds::ForHead{SensorIdName(sensor)});
  dds::Reader<msg::ServiceStatus> status(participant, dds::topics::kServiceStatus);
  if (!commands.WaitForMatched(std::chrono::seconds(10))) {
    throw Failure("no sensor service listening for calibration commands on domain " +
                  std::to_string(options.domain_id) + " within 10 s");
  }
  const std::string service = FindService(status, sensor);
  // The durable calibrations a running service already published: not the answer to stop.
  std::optional<InstallationCalibration> active;
  std::int64_t previous_computed = 0;
  std::int64_t previous_candidate = 0;
  for (const auto& m : TakeFromService(calibrations, sensor, service)) {
    previous_computed = m.computed_utc_unix_ns();
    active = dds::CalibrationFromMsg(m);
  }
  for (const auto& m : TakeFromService(candidates, sensor, service)) previous_candidate = m.computed_utc_unix_ns();
  if (*kind == msg::CALIBRATION_ACCEPT && previous_candidate == 0) {
    std::fprintf(stderr, "astrodeck calibration: warning: no candidate calibration of %s seen; sending accept anyway\n",
                 SensorIdName(sensor));
  }

  msg::CalibrationCommand command;
  command.sensor_id(static_cast<std::uint32_t>(sensor));
  command.request_id(request_id);
  command.command(*kind);
  command.utc_unix_ns(dds::NowUtcUnixNs());
  if (!commands.Write(command) || !commands.WaitForAcknowledgments(std::chrono::seconds(5))) {
    throw Failure("the calibration command was not acknowledged");
  }
  std::printf("%s sent to %s (service participant %s)\n", verb.c_str(), SensorIdName(sensor), service.c_str());
  if (*kind != msg::CALIBRATION_STOP && *kind != msg::CALIBRATION_ACCEPT) return 0;
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::duration<double>(timeout_s);
  while (std::chrono::steady_clock::now() < deadline) {
    for (const auto& m : TakeFromService(calibrations, sensor, service)) {
      if (m.computed_utc_unix_ns() == previous_computed) continue;
      PrintCalibration("active", dds::CalibrationFromMsg(m));
      return 0;
    }
    for (const auto& m : TakeFromService(candidates, sensor, service)) {
      if (*kind != msg::CALIBRATION_STOP || m.computed_utc_unix_ns() == previous_candidate) continue;
      const InstallationCalibration candidate = dds::CalibrationFromMsg(m);
      PrintCalibration("CANDIDATE", candidate);
      if (active) {
        const CalibrationChange change = CompareCalibrations(*active, candidate);
        std::printf("  moved %.1f arcsec from the active one (azimuth %+.1f, elevation %+.1f, roll %+.1f arcsec)\n",
                    change.rotation_arcsec, change.angles_arcsec.azimuth, change.angles_arcsec.elevation,
                    change.angles_arcsec.roll);
      }
      std::printf("  not in use: check the mount and the reference, then astrodeck calibration accept|reject --sensor %s\n",
                  SensorIdName(sensor));
      return 0;
    }
    calibrations.WaitForData(std::chrono::milliseconds(100));
    candidates.WaitForData(std::chrono::milliseconds(100));
  }
  throw Failure("no new calibration from " + std::string(SensorIdName(sensor)) +
                " (see its ServiceStatus last_error: too few frames, no reference attitude, no candidate?)");
}

}  // namespace astrodeck::cli
