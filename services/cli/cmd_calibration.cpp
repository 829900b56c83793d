// astrodeck calibration start|stop|abort --sensor A1: the operator's dock-calibration
// commands to a running astrodeck-sensor (CalibrationCommand topic). With stop, waits for the
// service's new InstallationCalibration and prints it.
#include <chrono>
#include <cstdio>
#include <thread>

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
    {"timeout", "S", "stop: seconds to wait for the new calibration (1..3600), default 60"},
};

}  // namespace

int RunCalibration(const std::vector<std::string>& argv) {
  const ParsedArgs args("calibration", kOptions, argv);
  if (args.help()) {
    std::printf(
        "usage: astrodeck calibration start|stop|abort --sensor A1|A2 [--domain N]\n\n"
        "start: the sensor service begins accumulating dock frames; stop: it solves, saves and\n"
        "publishes the installation calibration (printed here); abort: it discards them.\n\n%s",
        FormatOptions(kOptions).c_str());
    return 0;
  }
  if (args.positionals().size() != 1) throw UsageError("calibration: expected one of start, stop, abort");
  const std::string& verb = args.positionals()[0];
  msg::CalibrationCommandKind kind = msg::CALIBRATION_COMMAND_NONE;
  if (verb == "start") {
    kind = msg::CALIBRATION_START;
  } else if (verb == "stop") {
    kind = msg::CALIBRATION_STOP;
  } else if (verb == "abort") {
    kind = msg::CALIBRATION_ABORT;
  } else {
    throw UsageError("calibration: '" + verb + "' is not one of start, stop, abort");
  }
  SensorId sensor{};
  const std::string sensor_text = args.Required("sensor");
  if (!ParseSensorId(sensor_text, &sensor)) throw UsageError("calibration: --sensor " + sensor_text + ": " + kSensorIdAllowed);
  dds::ParticipantOptions options;
  options.domain_id = static_cast<std::uint32_t>(args.Integer("domain", 0, 232).value_or(0));
  options.profile = args.Value("dds-profile").value_or(dds::kParticipantProfile);
  options.name = "astrodeck-calibration";
  const double timeout_s = args.Number("timeout", 1, 3600, " s").value_or(60);
  const dds::Participant participant(options);
  dds::Writer<msg::CalibrationCommand> commands(participant, dds::topics::kCalibrationCommand);
  dds::Reader<msg::InstallationCalibration> calibrations(participant, dds::topics::kInstallationCalibration);
  if (!commands.WaitForMatched(std::chrono::seconds(10))) {
    throw Failure("no sensor service listening for calibration commands on domain " +
                  std::to_string(options.domain_id) + " within 10 s");
  }
  // The durable calibration a running service already published: not the answer to stop.
  std::this_thread::sleep_for(std::chrono::milliseconds(500));
  std::int64_t previous_computed = 0;
  for (const auto& m : calibrations.TakeAll()) {
    if (m.sensor_id() == static_cast<std::uint32_t>(sensor)) previous_computed = m.computed_utc_unix_ns();
  }
  msg::CalibrationCommand command;
  command.sensor_id(static_cast<std::uint32_t>(sensor));
  command.request_id(static_cast<std::uint32_t>(args.Integer("request-id", 0, 4294967295LL).value_or(1)));
  command.command(kind);
  command.utc_unix_ns(dds::NowUtcUnixNs());
  if (!commands.Write(command) || !commands.WaitForAcknowledgments(std::chrono::seconds(5))) {
    throw Failure("the calibration command was not acknowledged");
  }
  std::printf("%s sent to %s\n", verb.c_str(), SensorIdName(sensor));
  if (kind != msg::CALIBRATION_STOP) return 0;
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::duration<double>(timeout_s);
  while (std::chrono::steady_clock::now() < deadline) {
    for (const auto& m : calibrations.TakeAll()) {
      if (m.sensor_id() != static_cast<std::uint32_t>(sensor) || m.computed_utc_unix_ns() == previous_computed) continue;
      const InstallationCalibration c = dds::CalibrationFromMsg(m);
      std::printf("%s installation: azimuth %.8f deg, elevation %.8f deg, roll %.8f deg\n", SensorIdName(sensor),
                  c.angles.azimuth_rad * kRadToDeg, c.angles.elevation_rad * kRadToDeg, c.angles.roll_rad * kRadToDeg);
      std::printf("  sigma %.3f / %.3f / %.3f arcsec, std %.2f / %.2f / %.2f arcsec, %d frames, %d stars\n",
                  c.sigma_arcsec.azimuth, c.sigma_arcsec.elevation, c.sigma_arcsec.roll, c.std_arcsec.azimuth,
                  c.std_arcsec.elevation, c.std_arcsec.roll, c.frames_used, c.stars_used);
      return 0;
    }
    calibrations.WaitForData(std::chrono::milliseconds(200));
  }
  throw Failure("no new calibration from " + std::string(SensorIdName(sensor)) +
                " (see its ServiceStatus last_error: too few frames, no reference attitude?)");
}

}  // namespace astrodeck::cli
