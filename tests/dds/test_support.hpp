// Helpers shared by the DDS tests: a per-process domain id and a child process that is
// always killed and reaped.
#pragma once

#include <unistd.h>

#include <cstdint>

#include "astrodeck/dds/participant.hpp"
#include "astrodeck/testing/child_process.hpp"

namespace astrodeck::dds::test {

// astrodeck_dds_echo republishes what it reads on topic T under kEchoPrefix + T.
inline constexpr const char* kEchoPrefix = "echo/";

// Domain ids 10..199, from the pid, so that test processes running in parallel (ctest -j)
// do not discover each other. Stays below Fast DDS' port limit (domain id <= 232).
inline std::uint32_t TestDomainId() {
  return 10 + static_cast<std::uint32_t>(::getpid()) % 190;
}

// Options of a test participant: shared memory only, on `domain`, with the project's QoS
// file (the including test defines ASTRODECK_TEST_QOS_FILE).
#ifdef ASTRODECK_TEST_QOS_FILE
inline ParticipantOptions LocalParticipantOptions(std::uint32_t domain) {
  ParticipantOptions options;
  options.domain_id = domain;
  options.profile = kParticipantProfileLocal;
  options.qos_file = ASTRODECK_TEST_QOS_FILE;
  return options;
}
#endif

using ChildProcess = ::astrodeck::testing::ChildProcess;

}  // namespace astrodeck::dds::test
