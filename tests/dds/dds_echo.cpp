// astrodeck_dds_echo: subscribes to every astrodeck topic and republishes each sample
// unchanged on "echo/<topic>" with the same QoS profiles. The far end of the two-process
// round-trip test.
//
//   astrodeck_dds_echo --domain N --qos FILE [--profile P] [--timeout-s S]
//
// Exits 0 on SIGTERM/SIGINT or after the timeout, 1 if any sample could not be relayed,
// 2 on bad arguments or DDS set-up failure. Also exits when its parent dies.
#include <signal.h>
#include <sys/prctl.h>

#include <atomic>
#include <chrono>
#include <csignal>
#include <cstdlib>
#include <iostream>
#include <memory>
#include <string>
#include <thread>
#include <vector>

#include "astrodeck/dds/participant.hpp"
#include "astrodeck/dds/reader.hpp"
#include "astrodeck/dds/topics.hpp"
#include "astrodeck/dds/writer.hpp"
#include "test_support.hpp"

namespace {

namespace dds = astrodeck::dds;
namespace msg = astrodeck::msg;

volatile std::sig_atomic_t g_stop = 0;

void OnSignal(int) { g_stop = 1; }

class RelayBase {
 public:
  virtual ~RelayBase() = default;
  // Relays every sample received so far. Returns how many; counts failures.
  virtual int Pump() = 0;
  int failures() const { return failures_; }

 protected:
  int failures_ = 0;
};

template <typename T>
class Relay final : public RelayBase {
 public:
  Relay(const dds::Participant& participant, const dds::TopicSpec& spec)
      : reader_(participant, spec.name, spec.reader_profile),
        writer_(participant, std::string(dds::test::kEchoPrefix) + spec.name,
                spec.writer_profile) {}

  int Pump() override {
    int relayed = 0;
    while (auto sample = reader_.TakeOne()) {
      // A volatile sample written before the mirror reader matched would be lost.
      if (!writer_.WaitForMatched(std::chrono::seconds(10))) {
        std::cerr << "astrodeck_dds_echo: no reader on " << writer_.topic_name() << "\n";
        ++failures_;
        continue;
      }
      if (!writer_.Write(*sample)) {
        std::cerr << "astrodeck_dds_echo: write failed on " << writer_.topic_name() << "\n";
        ++failures_;
        continue;
      }
      ++relayed;
    }
    return relayed;
  }

 private:
  dds::Reader<T> reader_;
  dds::Writer<T> writer_;
};

template <typename T>
std::unique_ptr<RelayBase> MakeRelay(const dds::Participant& p, const dds::TopicSpec& spec) {
  return std::make_unique<Relay<T>>(p, spec);
}

int Usage() {
  std::cerr << "usage: astrodeck_dds_echo --domain N --qos FILE [--profile P] "
               "[--timeout-s S]\n";
  return 2;
}

}  // namespace

int main(int argc, char** argv) {
  // Dies with the test that started it, even if that test is killed with SIGKILL.
  ::prctl(PR_SET_PDEATHSIG, SIGTERM);
  struct sigaction action = {};
  action.sa_handler = OnSignal;
  ::sigaction(SIGTERM, &action, nullptr);
  ::sigaction(SIGINT, &action, nullptr);

  dds::ParticipantOptions options;
  options.profile = dds::kParticipantProfileLocal;
  options.name = "astrodeck_dds_echo";
  double timeout_s = 60.0;
  bool have_domain = false;
  try {
    for (int i = 1; i < argc; ++i) {
      const std::string arg = argv[i];
      if (i + 1 >= argc) return Usage();
      const std::string value = argv[++i];
      if (arg == "--domain") {
        options.domain_id = static_cast<std::uint32_t>(std::stoul(value));
        have_domain = true;
      } else if (arg == "--qos") {
        options.qos_file = value;
      } else if (arg == "--profile") {
        options.profile = value;
      } else if (arg == "--timeout-s") {
        timeout_s = std::stod(value);
      } else {
        return Usage();
      }
    }
  } catch (const std::exception&) {  // std::stoul / std::stod on a bad number
    return Usage();
  }
  if (!have_domain) return Usage();

  int failures = 0;
  try {
    namespace topics = dds::topics;
    dds::Participant participant(options);
    std::vector<std::unique_ptr<RelayBase>> relays;
    relays.push_back(MakeRelay<msg::RawImage>(participant, topics::kRawImage));
    relays.push_back(MakeRelay<msg::StarObservations>(participant, topics::kStarObservations));
    relays.push_back(MakeRelay<msg::SensorAttitude>(participant, topics::kSensorAttitude));
    relays.push_back(
        MakeRelay<msg::InstallationCalibration>(participant, topics::kInstallationCalibration));
    relays.push_back(MakeRelay<msg::ShipAttitude>(participant, topics::kShipAttitude));
    relays.push_back(
        MakeRelay<msg::RadarMountAttitude>(participant, topics::kRadarMountAttitude));
    relays.push_back(MakeRelay<msg::ShipPosition>(participant, topics::kShipPosition));
    relays.push_back(MakeRelay<msg::Weather>(participant, topics::kWeather));
    relays.push_back(MakeRelay<msg::ReferenceAttitude>(participant, topics::kReferenceAttitude));
    relays.push_back(MakeRelay<msg::ServiceStatus>(participant, topics::kServiceStatus));
    relays.push_back(
        MakeRelay<msg::CalibrationCommand>(participant, topics::kCalibrationCommand));
    std::cout << "astrodeck_dds_echo: relaying " << relays.size() << " topics on domain "
              << options.domain_id << std::endl;

    const auto deadline = std::chrono::steady_clock::now() +
                          std::chrono::duration_cast<std::chrono::steady_clock::duration>(
                              std::chrono::duration<double>(timeout_s));
    while (g_stop == 0 && std::chrono::steady_clock::now() < deadline) {
      int relayed = 0;
      for (auto& relay : relays) relayed += relay->Pump();
      // Polling keeps this helper simple; 2 ms is far below the test's timeouts.
      if (relayed == 0) std::this_thread::sleep_for(std::chrono::milliseconds(2));
    }
    for (const auto& relay : relays) failures += relay->failures();
  } catch (const std::exception& e) {
    std::cerr << "astrodeck_dds_echo: " << e.what() << "\n";
    return 2;
  }
  return failures == 0 ? 0 : 1;
}
