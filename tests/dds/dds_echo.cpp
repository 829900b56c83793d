// astrodeck_dds_echo: subscribes to every astrodeck topic and republishes each sample
// unchanged (the same serialized bytes, through the topic registry) on "echo/<topic>" with
// the same QoS profiles. The far end of the two-process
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
#include "astrodeck/dds/topic_registry.hpp"
#include "test_support.hpp"

namespace {

namespace dds = astrodeck::dds;

volatile std::sig_atomic_t g_stop = 0;

void OnSignal(int) { g_stop = 1; }

// One topic: every sample taken from the topic is written, as the same CDR bytes, on the
// mirror topic "echo/<topic>". Generic over the topic registry: no message type is named.
class Relay {
 public:
  Relay(const dds::Participant& participant, const dds::TopicType& type)
      : reader_(type.MakeReader(participant)),
        writer_(type.make_writer(participant, std::string(dds::test::kEchoPrefix) + type.topic->name,
                                 type.topic->writer_profile, type.topic->partition)) {}

  // Relays every sample received so far. Returns how many; counts failures.
  int Pump() {
    int relayed = 0;
    while (reader_->TakeSerialized(&cdr_)) {
      // A volatile sample written before the mirror reader matched would be lost.
      if (!writer_->WaitForMatched(std::chrono::seconds(10))) {
        std::cerr << "astrodeck_dds_echo: no reader on " << writer_->topic_name() << "\n";
        ++failures_;
        continue;
      }
      std::string error;
      if (!writer_->WriteSerialized(cdr_, &error)) {
        std::cerr << "astrodeck_dds_echo: " << error << "\n";
        ++failures_;
        continue;
      }
      ++relayed;
    }
    return relayed;
  }
  int failures() const { return failures_; }

 private:
  std::unique_ptr<dds::AnyReader> reader_;
  std::unique_ptr<dds::AnyWriter> writer_;
  std::vector<std::uint8_t> cdr_;
  int failures_ = 0;
};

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
    dds::Participant participant(options);
    std::vector<std::unique_ptr<Relay>> relays;
    for (const dds::TopicType& type : dds::TopicRegistry()) relays.push_back(std::make_unique<Relay>(participant, type));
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
