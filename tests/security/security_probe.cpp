// astrodeck_security_probe: a participant that tries what an intruder or a misconfigured
// system would, for the DDS Security tests. It authenticates as an identity of a
// make_security.sh folder (ASTRODECK_SECURITY_DIR / ASTRODECK_SECURITY_IDENTITY, as every
// astrodeck process), or with no security at all when those are unset.
//
//   astrodeck_security_probe --domain N --profile P MODE
//     listen SECONDS          subscribe to ShipAttitude for SECONDS (or until SIGTERM); prints
//                             "listened fused=N fake321=M fake322=K" (fakes: headings 321, 322 deg)
//     fake-ship COUNT HEADING publish COUNT fused ShipAttitude samples at 10 Hz with heading
//                             HEADING (321 or 322: one per kind of intruder)
//     command start|stop A1   publish one CalibrationCommand to head A1 (or A2)
//     observations A1 N SEQ   N StarObservations on head A1's topic (or A2's), frame_seq from SEQ
//     listen-observations S   every head's StarObservations for S seconds (or until SIGTERM);
//                             prints "observations 1000s=N ..." (counts by frame_seq thousand)
//
// Exit codes: 0 done; 3 the writer or reader was refused (its error printed: "refused: ..."),
// 4 the participant was refused ("participant refused: ..."), 2 bad arguments.
#include <chrono>
#include <csignal>
#include <cstdio>
#include <cstdlib>
#include <exception>
#include <map>
#include <memory>
#include <string>
#include <thread>

#include "astrodeck/dds/participant.hpp"
#include "astrodeck/dds/reader.hpp"
#include "astrodeck/dds/topics.hpp"
#include "astrodeck/dds/writer.hpp"

namespace {

namespace dds = astrodeck::dds;
namespace msg = astrodeck::msg;

volatile std::sig_atomic_t g_stop = 0;
void OnSignal(int) { g_stop = 1; }

int Usage(const std::string& why) {
  std::fprintf(stderr,
               "astrodeck_security_probe: %s\nusage: astrodeck_security_probe --domain N --profile P "
               "(listen SECONDS | fake-ship COUNT | command start|stop A1|A2)\n",
               why.c_str());
  return 2;
}

}  // namespace

int main(int argc, char** argv) {
  if (argc < 7 || std::string(argv[1]) != "--domain" || std::string(argv[3]) != "--profile") return Usage("bad arguments");
  const auto domain = static_cast<std::uint32_t>(std::strtoul(argv[2], nullptr, 10));
  const std::string profile = argv[4];
  const std::string mode = argv[5];
  std::signal(SIGTERM, OnSignal);  // listen: stop early and print what was heard
  std::unique_ptr<dds::Participant> participant;
  try {
    dds::ParticipantOptions options;
    options.domain_id = domain;
    options.profile = profile;
    options.name = "security-probe";
    participant = std::make_unique<dds::Participant>(options);
  } catch (const std::exception& e) {
    std::printf("participant refused: %s\n", e.what());
    return 4;
  }
  try {
    if (mode == "listen") {
      dds::Reader<msg::ShipAttitude> ships(*participant, dds::topics::kShipAttitude);
      long fused = 0, fake321 = 0, fake322 = 0;
      const auto end = std::chrono::steady_clock::now() + std::chrono::duration<double>(std::atof(argv[6]));
      while (g_stop == 0 && std::chrono::steady_clock::now() < end) {
        if (!ships.WaitForData(std::chrono::milliseconds(100))) continue;
        for (const msg::ShipAttitude& m : ships.TakeAll()) {
          if (m.source_id() != msg::SOURCE_ID_FUSED) continue;
          if (m.heading_deg() == 321.0) ++fake321;
          else if (m.heading_deg() == 322.0) ++fake322;
          else ++fused;
        }
      }
      std::printf("listened fused=%ld fake321=%ld fake322=%ld\n", fused, fake321, fake322);
      std::fflush(stdout);
    } else if (mode == "fake-ship" && argc == 8) {
      dds::Writer<msg::ShipAttitude> writer(*participant, dds::topics::kShipAttitude);
      const long count = std::atol(argv[6]);
      for (long i = 0; i < count; ++i) {
        msg::ShipAttitude m;
        m.source_id(msg::SOURCE_ID_FUSED);
        m.utc_unix_ns(1'900'000'000'000'000'000LL + i);
        m.heading_deg(std::atof(argv[7]));
        m.status(msg::SOLUTION_OK);
        m.heads_used_mask(3);
        (void)writer.Write(m);
        std::this_thread::sleep_for(std::chrono::milliseconds(100));
      }
      std::printf("published %ld fake ship attitudes to %d matched readers\n", count, writer.MatchedCount());
    } else if (mode == "command" && argc == 8) {
      const std::string what = argv[6];
      const std::string head = argv[7];
      dds::Writer<msg::CalibrationCommand> writer(*participant, dds::topics::kCalibrationCommand);
      const bool matched = writer.WaitForMatched(std::chrono::seconds(15));
      msg::CalibrationCommand m;
      m.sensor_id(head == "A2" ? msg::SENSOR_ID_A2 : msg::SENSOR_ID_A1);
      m.request_id(4242);
      m.command(what == "stop" ? msg::CALIBRATION_STOP : msg::CALIBRATION_START);
      (void)writer.Write(m);
      (void)writer.WaitForAcknowledgments(std::chrono::seconds(5));
      std::printf("command %s sent to %s (%s)\n", what.c_str(), head.c_str(), matched ? "matched" : "no reader matched");
    } else if (mode == "observations" && argc == 9) {
      // observations HEAD COUNT FIRST_SEQ: COUNT samples of HEAD on HEAD's topic
      // (astrodeck/HEAD/star_observations), frame_seq from FIRST_SEQ (a listener tells the
      // writers apart by it), at 10 Hz once matched.
      const std::string head = argv[6];
      dds::Writer<msg::StarObservations> writer(*participant, dds::topics::kStarObservations, dds::ForHead{head});
      (void)writer.WaitForMatched(std::chrono::seconds(10));
      const long count = std::atol(argv[7]);
      const auto first = static_cast<std::uint64_t>(std::atoll(argv[8]));
      for (long i = 0; i < count; ++i) {
        msg::StarObservations m;
        m.sensor_id(head == "A2" ? msg::SENSOR_ID_A2 : msg::SENSOR_ID_A1);
        m.frame_seq(first + static_cast<std::uint64_t>(i));
        (void)writer.Write(m);
        std::this_thread::sleep_for(std::chrono::milliseconds(100));
      }
      (void)writer.WaitForAcknowledgments(std::chrono::seconds(3));
      std::printf("a StarObservations writer for %s was created; %ld samples to %d matched readers\n", head.c_str(), count,
                  writer.MatchedCount());
    } else if (mode == "listen-observations") {
      // Every head's observations (every head's topic) for SECONDS or until SIGTERM; prints the
      // samples by frame_seq thousand: "observations 1000s=N 2000s=M 9000s=K".
      dds::Reader<msg::StarObservations> observations(*participant, dds::topics::kStarObservations);
      std::map<std::uint64_t, long> by_thousand;
      const auto end = std::chrono::steady_clock::now() + std::chrono::duration<double>(std::atof(argv[6]));
      while (g_stop == 0 && std::chrono::steady_clock::now() < end) {
        if (!observations.WaitForData(std::chrono::milliseconds(100))) continue;
        for (const msg::StarObservations& m : observations.TakeAll()) ++by_thousand[m.frame_seq() / 1000 * 1000];
      }
      std::printf("observations");
      for (const auto& [thousand, count] : by_thousand) std::printf(" %llus=%ld", static_cast<unsigned long long>(thousand), count);
      std::printf("\n");
      std::fflush(stdout);
    } else {
      return Usage("unknown mode " + mode);
    }
  } catch (const std::exception& e) {
    std::printf("refused: %s\n", e.what());
    return 3;
  }
  return 0;
}
