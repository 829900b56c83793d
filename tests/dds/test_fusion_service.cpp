// The fusion service end to end, every part real and in its own process: both heads are
// calibrated from a simulated dock night (`astrodeck calibrate`), then the simulator publishes
// the at-sea run live (A2 exposing 50 ms after A1, the ship rolling, the INS rates), two
// astrodeck-sensor processes measure, astrodeck-fusion fuses, and this test subscribes like a
// radar would. A2 is killed (-9) and restarted in the middle of the run.
#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <signal.h>
#include <unistd.h>

#include <chrono>
#include <cmath>
#include <filesystem>
#include <map>
#include <thread>

#include "astrodeck/dds/convert.hpp"
#include "astrodeck/dds/participant.hpp"
#include "astrodeck/dds/reader.hpp"
#include "astrodeck/dds/topics.hpp"
#include "test_support.hpp"

namespace astrodeck::dds {
namespace {

namespace fs = std::filesystem;
using Clock = std::chrono::steady_clock;

std::vector<std::string> SensorArgs(int sensor, std::uint32_t domain, const std::string& calibration_file) {
  return {ASTRODECK_SENSOR_EXE, "--config", "config/sensors/a" + std::to_string(sensor) + ".yaml", "--environment",
          "config/site-at-sea.yaml", "--mode", "measure", "--calibration-file", calibration_file, "--domain", std::to_string(domain),
          "--dds-profile", kParticipantProfileLocal, "--cache-dir", ASTRODECK_TEST_CACHE_DIR};
}

int RunToEnd(const std::vector<std::string>& argv) {
  test::ChildProcess process(argv);
  const auto deadline = Clock::now() + std::chrono::seconds(120);
  while (process.Running() && Clock::now() < deadline) std::this_thread::sleep_for(std::chrono::milliseconds(50));
  const int status = process.Stop(std::chrono::seconds(1));
  return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

// A fresh directory holding cal-a1.yaml and cal-a2.yaml, calibrated from a simulated dock
// night as in dock. Empty on failure.
std::string CalibrateInDock(const std::string& name) {
  const std::string dir = ::testing::TempDir() + name + "_" + std::to_string(::getpid());
  fs::remove_all(dir);
  fs::create_directories(dir);
  if (RunToEnd({ASTRODECK_EXE, "simulate", "config/scenarios/paper-dock.yaml", "--frames", "20", "--out", dir + "/dock"}) != 0) {
    return "";
  }
  for (int s : {1, 2}) {
    if (RunToEnd({ASTRODECK_EXE, "calibrate", dir + "/dock/A" + std::to_string(s), "--sensor",
                  "config/sensors/a" + std::to_string(s) + ".yaml", "--summary-only", "--out",
                  dir + "/cal-a" + std::to_string(s) + ".yaml", "--cache-dir", ASTRODECK_TEST_CACHE_DIR}) != 0) {
      return "";
    }
  }
  return dir;
}

test::ChildProcess StartFusion(std::uint32_t domain) {
  return test::ChildProcess({ASTRODECK_FUSION_EXE, "--config", "config/fusion.yaml", "--domain", std::to_string(domain),
                             "--dds-profile", kParticipantProfileLocal});
}

test::ChildProcess PublishScenario(const std::string& scenario, std::uint32_t domain, const std::vector<std::string>& extra = {}) {
  std::vector<std::string> argv{ASTRODECK_EXE, "simulate", scenario, "--publish", "--domain", std::to_string(domain),
                                "--dds-profile", kParticipantProfileLocal, "--rate", "0.5", "--wait-for-readers", "2"};
  argv.insert(argv.end(), extra.begin(), extra.end());
  return test::ChildProcess(argv);
}

TEST(FusionService, FusesTwoLiveHeadsDegradesWhenOneDiesAndRecovers) {
  const std::uint32_t domain = test::TestDomainId();
  // 1. Calibrations from a simulated dock night, as in dock.
  const std::string dir = CalibrateInDock("astrodeck_fusion");
  ASSERT_FALSE(dir.empty());

  // 2. The services. Fusion gets the calibrations from the sensors' durable topic.
  const Participant participant(test::LocalParticipantOptions(domain));
  Reader<msg::ShipAttitude> ships(participant, topics::kShipAttitude);
  Reader<msg::RadarMountAttitude> mounts(participant, topics::kRadarMountAttitude);
  Reader<msg::HeadAlignment> alignment(participant, topics::kHeadAlignment);
  Reader<msg::ServiceStatus> status(participant, topics::kServiceStatus);
  test::ChildProcess fusion = StartFusion(domain);
  test::ChildProcess a1(SensorArgs(1, domain, dir + "/cal-a1.yaml"));
  auto a2 = std::make_unique<test::ChildProcess>(SensorArgs(2, domain, dir + "/cal-a2.yaml"));
  ASSERT_TRUE(status.WaitForMatched(std::chrono::seconds(30), 3)) << "services did not come up";
  ASSERT_TRUE(ships.WaitForMatched(std::chrono::seconds(30), 3));  // fusion and the two sensors

  test::ChildProcess simulate = PublishScenario("config/scenarios/at-sea.yaml", domain);
  enum class Phase { kFusing, kKilled, kRestarted, kDone } phase = Phase::kFusing;
  std::map<msg::SolutionStatus, int> before, during, after;
  std::map<std::int64_t, msg::ShipAttitude> fused_by_time;
  int mounts_checked = 0;
  int alignment_samples = 0;
  bool stale_valid = false;
  int off_reference_epochs = 0;
  bool saw_deadline_report = false;
  bool saw_liveliness_report = false;
  Clock::time_point killed_at;
  Clock::time_point restarted_at;
  double degraded_after_s = -1.0;
  double fused_again_after_s = -1.0;
  const auto deadline = Clock::now() + std::chrono::seconds(150);
  while (Clock::now() < deadline && simulate.Running() && phase != Phase::kDone) {
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
    for (const msg::ShipAttitude& m : ships.TakeAll()) {
      if (m.source_id() != msg::SOURCE_ID_FUSED) continue;
      auto& counts = phase == Phase::kFusing ? before : phase == Phase::kKilled ? during : after;
      ++counts[m.status()];
      if (m.status() == msg::SOLUTION_OK) {
        fused_by_time[m.utc_unix_ns()] = m;
        // Time-skewed heads: A2 exposes 50 ms after A1 (at-sea.yaml); both are fused at A1's
        // epochs, which fall on the scenario's 100 ms grid.
        EXPECT_EQ(m.heads_used_mask(), 3u);
        if (m.utc_unix_ns() % 100'000'000 != 0) ++off_reference_epochs;
      }
      if (m.status() == msg::SOLUTION_NO_SOLUTION && (m.q_dp_from_deck().w() != 1.0 || m.heading_deg() != 0.0)) {
        stale_valid = true;  // an invalid sample must not carry an attitude
      }
      if (phase == Phase::kKilled && m.status() == msg::SOLUTION_DEGRADED && degraded_after_s < 0) {
        degraded_after_s = std::chrono::duration<double>(Clock::now() - killed_at).count();
        EXPECT_EQ(m.heads_used_mask(), 1u);  // A1 alone
      }
      if (phase == Phase::kRestarted && m.status() == msg::SOLUTION_OK && fused_again_after_s < 0) {
        fused_again_after_s = std::chrono::duration<double>(Clock::now() - restarted_at).count();
      }
    }
    for (const msg::RadarMountAttitude& m : mounts.TakeAll()) {
      const auto ship = fused_by_time.find(m.utc_unix_ns());
      if (m.mount_id() != 1 || ship == fused_by_time.end()) continue;
      // Mount 1 (stern radar) sits at azimuth 180 deg, level: the ship's heading + 180 deg.
      EXPECT_NEAR(std::remainder(m.heading_deg() - ship->second.heading_deg() - 180.0, 360.0), 0.0, 1e-6);
      EXPECT_NEAR(m.pitch_deg(), -ship->second.pitch_deg(), 1e-6);
      ++mounts_checked;
    }
    alignment_samples += static_cast<int>(alignment.TakeAll().size());
    for (const msg::ServiceStatus& m : status.TakeAll()) {
      // Fusion's QoS events on its inputs name the dead head: the 1 s deadline first, the
      // 5 s liveliness lease later (both before the restart at 15 s).
      if (m.kind() != msg::SERVICE_KIND_FUSION || phase != Phase::kKilled) continue;
      const std::string text = m.last_error().to_string();
      saw_deadline_report |= text.find("A2 stopped (star-observation deadline") != std::string::npos;
      saw_liveliness_report |= text.find("lost liveliness") != std::string::npos;
    }
    if (phase == Phase::kFusing && before[msg::SOLUTION_OK] >= 20) {
      ::kill(a2->pid(), SIGKILL);
      killed_at = Clock::now();
      phase = Phase::kKilled;
    } else if (phase == Phase::kKilled && during[msg::SOLUTION_DEGRADED] >= 10 &&
               Clock::now() - killed_at > std::chrono::seconds(15)) {
      // Restart only well after the dead participant's lease (10 s, config/qos) has expired: a
      // process started sooner on this host can take over the dead one's shared-memory port
      // while the simulator still writes to the old segment, and then gets no images (seen
      // under load with Fast DDS 2.9). A real restart by systemd comes after seconds too.
      a2->Stop(std::chrono::seconds(1));  // reap it
      a2 = std::make_unique<test::ChildProcess>(SensorArgs(2, domain, dir + "/cal-a2.yaml"));
      restarted_at = Clock::now();
      phase = Phase::kRestarted;
    } else if (phase == Phase::kRestarted && after[msg::SOLUTION_OK] >= 10) {
      phase = Phase::kDone;
    }
  }
  EXPECT_EQ(phase, Phase::kDone) << "fused before " << before[msg::SOLUTION_OK] << ", degraded while A2 was dead "
                                 << during[msg::SOLUTION_DEGRADED] << ", fused after the restart "
                                 << after[msg::SOLUTION_OK];
  EXPECT_FALSE(stale_valid);
  EXPECT_EQ(off_reference_epochs, 0);
  EXPECT_TRUE(saw_deadline_report);
  EXPECT_TRUE(saw_liveliness_report);
  EXPECT_GT(mounts_checked, 10);
  EXPECT_GT(alignment_samples, 10);
  // Wall-clock reactions at half real time, for the record (the targets are measured at real
  // time in the benchmark, not asserted here on a shared machine).
  std::printf("degraded %.2f s after kill -9 of A2, fused again %.2f s after its restart\n", degraded_after_s,
              fused_again_after_s);
  EXPECT_GE(degraded_after_s, 0.0);
  EXPECT_GE(fused_again_after_s, 0.0);
}

TEST(FusionService, AHeadTurnedOneArcminuteSinceItsCalibrationIsLeftOutAndAlarmed) {
  // Calibrated in dock, then at sea the hull has turned A2 by ~1' (at-sea-flexure.yaml): its
  // calibration is 1' off. Fusion's consistency test leaves A2 out (single, A1 alone, the
  // reason naming A2) and the head-alignment monitor raises its alarm on the topic.
  const std::uint32_t domain = test::TestDomainId();
  const std::string dir = CalibrateInDock("astrodeck_fusion_flexure");
  ASSERT_FALSE(dir.empty());
  const Participant participant(test::LocalParticipantOptions(domain));
  Reader<msg::ShipAttitude> ships(participant, topics::kShipAttitude);
  Reader<msg::HeadAlignment> alignment(participant, topics::kHeadAlignment);
  Reader<msg::ServiceStatus> status(participant, topics::kServiceStatus);
  test::ChildProcess fusion = StartFusion(domain);
  test::ChildProcess a1(SensorArgs(1, domain, dir + "/cal-a1.yaml"));
  test::ChildProcess a2(SensorArgs(2, domain, dir + "/cal-a2.yaml"));
  ASSERT_TRUE(status.WaitForMatched(std::chrono::seconds(30), 3)) << "services did not come up";
  ASSERT_TRUE(ships.WaitForMatched(std::chrono::seconds(30), 3));
  test::ChildProcess simulate = PublishScenario("config/scenarios/at-sea-flexure.yaml", domain, {"--frames", "60"});

  int fused = 0;
  int a1_alone = 0;
  bool alarm = false;
  double alarm_angle_arcsec = 0.0;
  bool reason_names_a2 = false;
  const auto deadline = Clock::now() + std::chrono::seconds(90);
  while (Clock::now() < deadline && simulate.Running()) {
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
    for (const msg::ShipAttitude& m : ships.TakeAll()) {
      if (m.source_id() != msg::SOURCE_ID_FUSED) continue;
      fused += m.status() == msg::SOLUTION_OK;
      a1_alone += m.status() == msg::SOLUTION_DEGRADED && m.heads_used_mask() == 1u;
    }
    for (const msg::HeadAlignment& m : alignment.TakeAll()) {
      if (m.first_sensor_id() == 1u && m.second_sensor_id() == 2u && m.alarm()) {
        alarm = true;
        alarm_angle_arcsec = m.angle_arcsec();
      }
    }
    for (const msg::ServiceStatus& m : status.TakeAll()) {
      if (m.kind() != msg::SERVICE_KIND_FUSION) continue;
      reason_names_a2 |= m.last_error().to_string().find("A2 inconsistent with A1") != std::string::npos;
    }
  }
  EXPECT_FALSE(simulate.Running()) << "the run did not finish in time";
  EXPECT_GE(a1_alone, 30);
  EXPECT_LE(fused, 2) << "a head 1' off was fused";  // at most while the first frames arrive
  EXPECT_TRUE(alarm);
  EXPECT_NEAR(alarm_angle_arcsec, 61.4, 5.0);  // the truth's turn of A2 against A1
  EXPECT_TRUE(reason_names_a2);
}

TEST(FusionServiceUsage, ACalibrationForAnUnknownHeadIsAUsageError) {
  test::ChildProcess fusion({ASTRODECK_FUSION_EXE, "--config", "config/fusion.yaml", "--calibration", "A5=x.yaml"});
  const auto deadline = Clock::now() + std::chrono::seconds(20);
  while (fusion.Running() && Clock::now() < deadline) std::this_thread::sleep_for(std::chrono::milliseconds(20));
  const int status = fusion.Stop(std::chrono::seconds(1));
  ASSERT_TRUE(WIFEXITED(status));
  EXPECT_EQ(WEXITSTATUS(status), 2);
}

}  // namespace
}  // namespace astrodeck::dds
