// astrodeck_attitude_consumer: a radar's view of the attitude, for the multi-host test. It
// subscribes to ShipAttitude and RadarMountAttitude like another team's system would, and
// prints one line per fused ShipAttitude (stdout, flushed) and a summary when it stops:
//
//   ship STATUS HEADS_MASK UTC_NS HEADING_DEG PITCH_DEG ROLL_DEG
//   summary received=N ok=N degraded=N other=N mounts=N backwards=N runs=OK:12,DEGRADED:40,OK:30
//
// `backwards` counts valid (OK or DEGRADED) fused attitudes whose epoch is not later than the
// previous valid one: an old attitude delivered after a link came back. `runs` is the
// sequence of status runs, for the test to check fused -> single -> fused.
//
//   astrodeck_attitude_consumer --domain N --profile P [--timeout-s S]
//
// Exits 0 on SIGTERM/SIGINT or after the timeout, 2 on bad arguments or DDS set-up failure.
#include <signal.h>

#include <chrono>
#include <csignal>
#include <cstdio>
#include <cstdlib>
#include <exception>
#include <string>
#include <vector>

#include "astrodeck/dds/participant.hpp"
#include "astrodeck/dds/reader.hpp"
#include "astrodeck/dds/topics.hpp"

namespace {

namespace dds = astrodeck::dds;
namespace msg = astrodeck::msg;

volatile std::sig_atomic_t g_stop = 0;
void OnSignal(int) { g_stop = 1; }

const char* StatusName(msg::SolutionStatus status) {
  switch (status) {
    case msg::SOLUTION_OK: return "OK";
    case msg::SOLUTION_DEGRADED: return "DEGRADED";
    case msg::SOLUTION_STALE: return "STALE";
    case msg::SOLUTION_NO_SOLUTION: return "NO_SOLUTION";
    default: return "UNKNOWN";
  }
}

bool Valid(msg::SolutionStatus status) { return status == msg::SOLUTION_OK || status == msg::SOLUTION_DEGRADED; }

int Usage(const char* why) {
  std::fprintf(stderr, "astrodeck_attitude_consumer: %s\nusage: astrodeck_attitude_consumer --domain N --profile P [--timeout-s S]\n",
               why);
  return 2;
}

}  // namespace

int main(int argc, char** argv) {
  long domain = -1;
  std::string profile;
  double timeout_s = 600.0;
  for (int i = 1; i < argc; ++i) {
    const std::string arg = argv[i];
    if (i + 1 >= argc) return Usage(("missing value for " + arg).c_str());
    const std::string value = argv[++i];
    char* end = nullptr;
    if (arg == "--domain") {
      domain = std::strtol(value.c_str(), &end, 10);
      if (*end != '\0' || domain < 0 || domain > 232) return Usage("--domain: an integer 0..232");
    } else if (arg == "--profile") {
      profile = value;
    } else if (arg == "--timeout-s") {
      timeout_s = std::strtod(value.c_str(), &end);
      if (*end != '\0' || !(timeout_s > 0.0)) return Usage("--timeout-s: seconds > 0");
    } else {
      return Usage(("unknown argument " + arg).c_str());
    }
  }
  if (domain < 0 || profile.empty()) return Usage("--domain and --profile are required");
  std::signal(SIGTERM, OnSignal);
  std::signal(SIGINT, OnSignal);

  try {
    dds::ParticipantOptions options;
    options.domain_id = static_cast<std::uint32_t>(domain);
    options.profile = profile;
    options.name = "radar-consumer";
    const dds::Participant participant(options);
    dds::Reader<msg::ShipAttitude> ships(participant, dds::topics::kShipAttitude);
    dds::Reader<msg::RadarMountAttitude> mounts(participant, dds::topics::kRadarMountAttitude);

    long received = 0, ok = 0, degraded = 0, other = 0, mount_samples = 0, backwards = 0;
    std::int64_t last_valid_ns = 0;
    std::string runs;
    std::string run_status;
    long run_length = 0;
    auto close_run = [&] {
      if (run_length == 0) return;
      runs += (runs.empty() ? "" : ",") + run_status + ":" + std::to_string(run_length);
    };
    const auto deadline = std::chrono::steady_clock::now() + std::chrono::duration<double>(timeout_s);
    while (g_stop == 0 && std::chrono::steady_clock::now() < deadline) {
      if (!ships.WaitForData(std::chrono::milliseconds(100))) continue;
      for (const msg::ShipAttitude& m : ships.TakeAll()) {
        if (m.source_id() != msg::SOURCE_ID_FUSED) continue;
        ++received;
        const std::string status = StatusName(m.status());
        if (m.status() == msg::SOLUTION_OK) ++ok;
        else if (m.status() == msg::SOLUTION_DEGRADED) ++degraded;
        else ++other;
        if (Valid(m.status())) {
          if (last_valid_ns != 0 && m.utc_unix_ns() <= last_valid_ns) ++backwards;
          if (m.utc_unix_ns() > last_valid_ns) last_valid_ns = m.utc_unix_ns();
        }
        if (status != run_status) {
          close_run();
          run_status = status;
          run_length = 0;
        }
        ++run_length;
        std::printf("ship %s %u %lld %.9f %.9f %.9f\n", status.c_str(), m.heads_used_mask(),
                    static_cast<long long>(m.utc_unix_ns()), m.heading_deg(), m.pitch_deg(), m.roll_deg());
        std::fflush(stdout);
      }
      mount_samples += static_cast<long>(mounts.TakeAll().size());
    }
    close_run();
    std::printf("summary received=%ld ok=%ld degraded=%ld other=%ld mounts=%ld backwards=%ld runs=%s\n", received, ok,
                degraded, other, mount_samples, backwards, runs.c_str());
    std::fflush(stdout);
    return 0;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "astrodeck_attitude_consumer: %s\n", e.what());
    return 2;
  }
}
