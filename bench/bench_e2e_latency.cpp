// End-to-end latency over DDS, real processes on this host: from a raw image published to the
// fused ShipAttitude published (issue 11's target: median <= 15 ms, p99 <= 40 ms with two
// heads at 10 Hz).
//
//   astrodeck_bench_e2e_latency [frames] [scenario] [repeat]
//       defaults: 300, config/scenarios/at-sea.yaml, 1
//
// The frame rate (issue 12, part 5): `astrodeck_bench_e2e_latency 500
// config/scenarios/at-sea-50hz.yaml 30` plays 10 s of two heads at 50 Hz thirty times (5 min,
// `simulate --repeat`), and reports each head's frames published and processed (the services'
// ServiceStatus.frames_processed: a frame not processed was dropped) and the CPU each process
// used (/proc/PID/stat) and its peak resident memory (VmHWM, /proc/PID/status).
//
// Both heads are calibrated from a simulated dock night first (`astrodeck calibrate`), then
// `astrodeck simulate --publish` plays the scenario at real time into two astrodeck-sensor
// processes and astrodeck-fusion, all on shared memory. This probe subscribes to the raw
// images, the star observations and the ship attitude, and compares the writers' source
// timestamps (one host, one clock).
//
// LATENCY of a fused epoch E (the reference head's mid-exposure):
//   t(ShipAttitude of E published) - t(the newest raw image that can be in it published),
// where "can be in it" means: exposed within max_skew (0.06 s) of E and published before the
// ShipAttitude. With A2 exposing 50 ms after A1 (at-sea.yaml) that is A1's image of E; with
// simultaneous exposures, the later of the two. The sensor stage (raw image -> that head's
// StarObservations published) is reported beside it.
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <limits>
#include <map>
#include <string>
#include <thread>
#include <utility>
#include <vector>

#include <unistd.h>

#include "astrodeck/dds/convert.hpp"
#include "astrodeck/dds/participant.hpp"
#include "astrodeck/dds/reader.hpp"
#include "astrodeck/dds/topics.hpp"
#include "astrodeck/testing/child_process.hpp"

namespace {

namespace fs = std::filesystem;
using astrodeck::testing::ChildProcess;
using Clock = std::chrono::steady_clock;
namespace dds = astrodeck::dds;
namespace msg = astrodeck::msg;

constexpr std::int64_t kMaxSkewNs = 60'000'000;  // config/fusion.yaml max_skew_s

int RunToEnd(const std::vector<std::string>& argv) {
  ChildProcess process(argv);
  while (process.Running()) std::this_thread::sleep_for(std::chrono::milliseconds(50));
  const int status = process.Stop(std::chrono::seconds(1));
  return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

double Percentile(std::vector<double> values, double p) {
  if (values.empty()) return 0.0;
  std::sort(values.begin(), values.end());
  const auto index = static_cast<std::size_t>(p * static_cast<double>(values.size() - 1) + 0.5);
  return values[std::min(index, values.size() - 1)];
}

void Print(const char* what, const std::vector<double>& ms) {
  std::printf("  %-44s %6zu  median %6.2f  p90 %6.2f  p99 %6.2f  max %7.2f ms\n", what, ms.size(), Percentile(ms, 0.5),
              Percentile(ms, 0.9), Percentile(ms, 0.99), ms.empty() ? 0.0 : *std::max_element(ms.begin(), ms.end()));
}

}  // namespace

int main(int argc, char** argv) {
  const std::string frames = argc > 1 ? argv[1] : "300";
  const std::string scenario = argc > 2 ? argv[2] : "config/scenarios/at-sea.yaml";
  const std::string repeat = argc > 3 ? argv[3] : "1";
  // The sensors' site, weather and Earth orientation of the scenario's night.
  const std::string environment =
      scenario.find("at-sea") != std::string::npos ? "config/site-at-sea.yaml" : "config/site.yaml";
  if (chdir(ASTRODECK_SOURCE_DIR) != 0) return 1;
  const std::string cache = std::getenv("ASTRODECK_CACHE_DIR") ? std::getenv("ASTRODECK_CACHE_DIR") : "";
  std::vector<std::string> cache_args;
  if (!cache.empty()) cache_args = {"--cache-dir", cache};

  const std::string dir = fs::temp_directory_path().string() + "/astrodeck_e2e_" + std::to_string(::getpid());
  fs::remove_all(dir);
  fs::create_directories(dir);
  std::fprintf(stderr, "calibrating A1 and A2 from a simulated dock night in %s ...\n", dir.c_str());
  if (RunToEnd({ASTRODECK_EXE, "simulate", "config/scenarios/paper-dock.yaml", "--frames", "20", "--out", dir + "/dock"}) != 0) {
    return 1;
  }
  for (const char* head : {"1", "2"}) {
    std::vector<std::string> args{ASTRODECK_EXE, "calibrate", dir + "/dock/A" + std::string(head), "--sensor",
                                  std::string("config/sensors/a") + head + ".yaml", "--summary-only", "--out",
                                  dir + "/cal-a" + head + ".yaml"};
    args.insert(args.end(), cache_args.begin(), cache_args.end());
    if (RunToEnd(args) != 0) return 1;
  }

  const std::uint32_t domain = 200 + static_cast<std::uint32_t>(::getpid()) % 30;
  dds::ParticipantOptions options;
  options.domain_id = domain;
  options.profile = dds::kParticipantProfileLocal;
  options.name = "astrodeck-bench-e2e";
  const dds::Participant participant(options);
  dds::Reader<msg::RawImage> images(participant, dds::topics::kRawImage);
  dds::Reader<msg::StarObservations> observations(participant, dds::topics::kStarObservations);
  dds::Reader<msg::ShipAttitude> ships(participant, dds::topics::kShipAttitude);
  dds::Reader<msg::ServiceStatus> statuses_in(participant, dds::topics::kServiceStatus);

  const std::string d = std::to_string(domain);
  ChildProcess fusion({ASTRODECK_FUSION_EXE, "--config", "config/fusion.yaml", "--domain", d, "--dds-profile",
                       dds::kParticipantProfileLocal});
  std::vector<std::unique_ptr<ChildProcess>> sensors;
  for (const char* head : {"1", "2"}) {
    std::vector<std::string> args{ASTRODECK_SENSOR_EXE, "--config", std::string("config/sensors/a") + head + ".yaml",
                                  "--environment", environment, "--mode", "measure", "--calibration-file",
                                  dir + "/cal-a" + head + ".yaml", "--domain", d, "--dds-profile",
                                  dds::kParticipantProfileLocal};
    args.insert(args.end(), cache_args.begin(), cache_args.end());
    sensors.push_back(std::make_unique<ChildProcess>(args));
  }
  if (!ships.WaitForMatched(std::chrono::seconds(60), 3)) {
    std::fprintf(stderr, "the services did not come up\n");
    return 1;
  }
  std::this_thread::sleep_for(std::chrono::seconds(2));  // calibrations delivered, databases loaded
  std::fprintf(stderr, "publishing %s frames per head of %s at real time ...\n", frames.c_str(), scenario.c_str());
  const auto cpu_s = [](pid_t pid) {
    std::ifstream stat("/proc/" + std::to_string(pid) + "/stat");
    std::string text;
    std::getline(stat, text);
    const std::size_t close = text.rfind(')');
    if (close == std::string::npos) return -1.0;
    std::istringstream fields(text.substr(close + 2));
    std::string field;
    double ticks = 0.0;
    for (int i = 3; i <= 15 && fields >> field; ++i) {
      if (i == 14 || i == 15) ticks += std::stod(field);  // utime, stime
    }
    return ticks / static_cast<double>(::sysconf(_SC_CLK_TCK));
  };
  ChildProcess simulate({ASTRODECK_EXE, "simulate", scenario, "--publish", "--frames", frames, "--domain", d,
                         "--dds-profile", dds::kParticipantProfileLocal, "--rate", "1", "--wait-for-readers", "4", "--prerender",
                         "--repeat", repeat});

  // Source times by (sensor, exposure utc).
  std::map<std::pair<std::uint32_t, std::int64_t>, std::int64_t> image_ns, observation_ns;
  struct Fused {
    std::int64_t epoch_ns, ship_ns;  // epoch utc, ShipAttitude source time
    bool single;                     // status single (DEGRADED): a head missing or left out
  };
  std::vector<Fused> fused;
  std::map<msg::SolutionStatus, int> statuses;
  std::vector<double> transport_ms;  // raw image written -> taken here (at most 5 ms of polling)
  // CPU seconds of fusion and each sensor when the first image arrives (after the render).
  std::vector<double> cpu_at_start;
  Clock::time_point run_start{};
  while (simulate.Running()) {
    (void)images.WaitForData(std::chrono::milliseconds(5));
    for (const auto& s : images.TakeAllStamped()) {
      if (cpu_at_start.empty()) {
        run_start = Clock::now();
        cpu_at_start.push_back(cpu_s(fusion.pid()));
        for (const auto& sensor : sensors) cpu_at_start.push_back(cpu_s(sensor->pid()));
      }
      image_ns[{s.sample.sensor_id(), s.sample.utc_unix_ns()}] = s.source_unix_ns;
      transport_ms.push_back(static_cast<double>(dds::NowUtcUnixNs() - s.source_unix_ns) * 1e-6);
    }
    for (const auto& s : observations.TakeAllStamped()) {
      observation_ns[{s.sample.sensor_id(), s.sample.utc_unix_ns()}] = s.source_unix_ns;
    }
    for (const auto& s : ships.TakeAllStamped()) {
      if (s.sample.source_id() != msg::SOURCE_ID_FUSED) continue;
      ++statuses[s.sample.status()];
      if (s.sample.status() == msg::SOLUTION_OK || s.sample.status() == msg::SOLUTION_DEGRADED) {
        fused.push_back({s.sample.utc_unix_ns(), s.source_unix_ns, s.sample.status() == msg::SOLUTION_DEGRADED});
      }
    }
  }
  std::this_thread::sleep_for(std::chrono::milliseconds(500));
  for (const auto& s : ships.TakeAllStamped()) {
    if (s.sample.source_id() == msg::SOURCE_ID_FUSED && s.sample.status() != msg::SOLUTION_NO_SOLUTION) {
      ++statuses[s.sample.status()];
      fused.push_back({s.sample.utc_unix_ns(), s.source_unix_ns, s.sample.status() == msg::SOLUTION_DEGRADED});
    }
  }

  // The whole run, and split: epochs fused from both heads, and single-head epochs (fusion
  // publishes those only once it has waited out the missing head, so their latency includes
  // that wait; in paper-dock A2 stops 40 frames before A1).
  // Frames each head published and its service processed (its last status, which comes
  // within a second of the last frame), and the CPU each process used.
  // Each head publishes all its frames once per pass (the scenario has at least `frames`).
  std::map<std::uint32_t, std::uint64_t> published, seen;
  for (const auto& [key, ns] : image_ns) ++seen[key.first];
  for (const auto& [sensor, count] : seen) published[sensor] = std::stoull(frames) * std::stoull(repeat);
  std::this_thread::sleep_for(std::chrono::milliseconds(1500));
  std::map<std::uint32_t, msg::ServiceStatus> last_status;
  for (const auto& s : statuses_in.TakeAll()) {
    if (s.kind() == msg::SERVICE_KIND_SENSOR) last_status[s.sensor_id()] = s;
  }
  const double run_s = std::chrono::duration<double>(Clock::now() - run_start).count();
  // Peak resident memory of a process so far (VmHWM, /proc/PID/status), MiB.
  const auto peak_rss_mib = [](pid_t pid) {
    std::ifstream status("/proc/" + std::to_string(pid) + "/status");
    for (std::string line; std::getline(status, line);) {
      if (line.rfind("VmHWM:", 0) == 0) return std::stod(line.substr(6)) / 1024.0;  // kB
    }
    return -1.0;
  };
  std::vector<std::pair<std::string, double>> cpu;
  std::vector<double> peak_mib;
  if (!cpu_at_start.empty()) {
    cpu.emplace_back("astrodeck-fusion", cpu_s(fusion.pid()) - cpu_at_start[0]);
    peak_mib.push_back(peak_rss_mib(fusion.pid()));
    for (std::size_t i = 0; i < sensors.size(); ++i) {
      cpu.emplace_back("astrodeck-sensor A" + std::to_string(i + 1), cpu_s(sensors[i]->pid()) - cpu_at_start[i + 1]);
      peak_mib.push_back(peak_rss_mib(sensors[i]->pid()));
    }
  }

  std::vector<double> end_to_end_ms, both_heads_ms, single_ms, sensor_ms[2];
  int unmatched = 0;
  for (const auto& [epoch, ship_ns, single] : fused) {
    std::int64_t newest = 0;
    for (auto it = image_ns.begin(); it != image_ns.end(); ++it) {
      const std::int64_t utc = it->first.second;
      if (utc >= epoch - kMaxSkewNs && utc <= epoch + kMaxSkewNs && it->second <= ship_ns) newest = std::max(newest, it->second);
    }
    if (newest == 0) {
      ++unmatched;  // the probe missed that image (keep-last 2)
      continue;
    }
    end_to_end_ms.push_back(static_cast<double>(ship_ns - newest) * 1e-6);
    (single ? single_ms : both_heads_ms).push_back(end_to_end_ms.back());
  }
  for (const auto& [key, obs_ns] : observation_ns) {
    const auto image = image_ns.find(key);
    if (image != image_ns.end() && key.first >= 1 && key.first <= 2) {
      sensor_ms[key.first - 1].push_back(static_cast<double>(obs_ns - image->second) * 1e-6);
    }
  }
  std::printf("end-to-end latency, %s, %s frames per head at real time (2 cores, shared memory):\n", scenario.c_str(),
              frames.c_str());
  Print("raw image -> fused ShipAttitude", end_to_end_ms);
  Print("  of which fused from both heads", both_heads_ms);
  Print("  of which single (a head missing)", single_ms);
  Print("raw image -> this probe (transport, 2 MiB)", transport_ms);
  Print("raw image -> StarObservations, A1 (sensor)", sensor_ms[0]);
  Print("raw image -> StarObservations, A2 (sensor)", sensor_ms[1]);
  std::printf("  fused ShipAttitude samples: fused %d, single %d, invalid %d; %d epochs without a probe image\n",
              statuses[msg::SOLUTION_OK], statuses[msg::SOLUTION_DEGRADED], statuses[msg::SOLUTION_NO_SOLUTION], unmatched);
  for (const auto& [sensor, count] : published) {
    const auto status = last_status.find(sensor);
    const std::uint64_t processed = status == last_status.end() ? 0 : status->second.frames_processed();
    std::printf("  A%u: %llu frames published, %llu processed by its service (%lld dropped), %llu seen by this probe\n",
                sensor, static_cast<unsigned long long>(count), static_cast<unsigned long long>(processed),
                static_cast<long long>(count) - static_cast<long long>(processed),
                static_cast<unsigned long long>(seen[sensor]));
  }
  // Where the probe's missing frames were: gaps in each head's stamps (frames are 1 / rate
  // apart), as seconds from the head's first frame.
  for (const auto& [sensor, count] : seen) {
    std::vector<std::int64_t> utc;
    for (const auto& [key, ns] : image_ns) {
      if (key.first == sensor) utc.push_back(key.second);
    }
    std::sort(utc.begin(), utc.end());
    std::int64_t period = std::numeric_limits<std::int64_t>::max();
    for (std::size_t i = 1; i < utc.size(); ++i) period = std::min(period, utc[i] - utc[i - 1]);
    std::string gaps;
    int shown = 0;
    for (std::size_t i = 1; i < utc.size() && shown < 12; ++i) {
      if (utc[i] - utc[i - 1] > period + period / 2) {
        gaps += " " + std::to_string(static_cast<double>(utc[i - 1] - utc.front()) * 1e-9).substr(0, 6) + " s (" +
                std::to_string((utc[i] - utc[i - 1]) / period - 1) + ")";
        ++shown;
      }
    }
    if (!gaps.empty()) std::printf("  A%u frames the probe missed, after:%s\n", sensor, gaps.c_str());
  }
  for (std::size_t i = 0; i < cpu.size(); ++i) {
    std::printf("  CPU %-22s %7.1f s over %.0f s (%.0f %% of one core), peak RSS %.0f MiB\n", cpu[i].first.c_str(),
                cpu[i].second, run_s, 100.0 * cpu[i].second / run_s, peak_mib[i]);
  }
  fusion.Stop(std::chrono::seconds(3));
  for (auto& s : sensors) s->Stop(std::chrono::seconds(3));
  fs::remove_all(dir);
  return end_to_end_ms.empty() ? 1 : 0;
}
