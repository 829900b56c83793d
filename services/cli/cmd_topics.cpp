// astrodeck topics: the DDS topic table, for the teams whose systems subscribe.
#include <cstdio>

#include "astrodeck/dds/participant.hpp"
#include "astrodeck/dds/topics.hpp"
#include "commands.hpp"

namespace astrodeck::cli {

int RunTopics(const std::vector<std::string>& argv) {
  const ParsedArgs args("topics", {}, argv);
  if (args.help()) {
    std::printf("usage: astrodeck topics\n\nLists every DDS topic with its type and the QoS "
                "profiles of its writers and readers.\n");
    return 0;
  }
  if (!args.positionals().empty()) throw UsageError("topics: takes no arguments");
  std::printf("%-36s %-40s %-20s %-20s %s\n", "topic", "type", "writer profile", "reader profile", "partition");
  for (const dds::TopicSpec& spec : dds::topics::kAll) {
    const std::string partition =
        *spec.partition == '\0' ? "(default)" : std::string(dds::kSensorPartitionPrefix) + "<head> (" + spec.partition + ": all)";
    std::printf("%-36s %-40s %-20s %-20s %s\n", spec.name, spec.type_name, spec.writer_profile, spec.reader_profile,
                partition.c_str());
  }
  std::printf("\nQoS profiles: %s (override with ASTRODECK_QOS_FILE)\n",
              dds::DefaultQosFile().c_str());
  std::printf("Participant profiles: %s (shared memory + UDPv4), %s (the same, discovery servers from %s),\n"
              "  %s (shared memory only)\n",
              dds::kParticipantProfile, dds::kParticipantProfileDs, dds::kDiscoveryServerEnv, dds::kParticipantProfileLocal);
  return 0;
}

}  // namespace astrodeck::cli
