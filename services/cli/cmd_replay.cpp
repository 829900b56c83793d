// astrodeck replay: an MCAP recording republished on its DDS topics with the original timing
// (or faster), or --info: its channels, counts, time span and a check of every CRC.
#include <cmath>
#include <cstdio>

#include "astrodeck/app/program.hpp"
#include "astrodeck/core/time.hpp"
#include "astrodeck/record/recording.hpp"
#include "commands.hpp"
#include "progress.hpp"

namespace astrodeck::cli {
namespace {

const std::vector<OptionSpec> kOptions = {
    {"info", "", "print the channels, counts, time span and CRC check; publish nothing"},
    {"rate", "R|max", "speed: 1 = as recorded (default), 2 = twice as fast (0.01..1000), max = no waiting"},
    {"topics", "LIST", "comma-separated topics to replay (short names or all), default all"},
    {"start", "S", "skip the first S seconds (from the first message), default 0"},
    {"end", "S", "stop at S seconds (from the first message), default the end"},
    {"wait", "S", "seconds to wait for readers to match before the first message (0..60), default 2"},
    {"readers", "N", "wait (within --wait) until every replayed topic has N readers (0..64), default 0: until one has"},
    {"domain", "N", "DDS domain id (0..232), default 0"},
    {"dds-profile", "NAME", "participant profile, default astrodeck_participant"},
};

std::string Utc(std::uint64_t unix_ns) {
  return unix_ns == 0 ? "-" : FormatIso8601Utc(UtcFromUnixNs(static_cast<std::int64_t>(unix_ns)));
}

int PrintInfo(const std::string& path) {
  std::string error;
  std::unique_ptr<mcap::Reader> reader = mcap::Reader::Open(path, &error);
  if (reader == nullptr) throw Failure(error);
  if (!reader->ReadAll([](const mcap::Channel&, const mcap::Message&) { return true; }, &error)) throw Failure(error);
  const mcap::FileInfo& info = reader->info();
  const mcap::Statistics& counted = info.counted;
  std::printf("%s: MCAP, library '%s'%s\n", path.c_str(), info.library.c_str(),
              info.truncated ? ", NOT CLOSED (a killed recorder): read to its last whole record" : "");
  std::printf("  messages %llu in %u chunks, %s to %s (%.1f s)\n", static_cast<unsigned long long>(counted.message_count),
              counted.chunk_count, Utc(counted.message_start_time_ns).c_str(), Utc(counted.message_end_time_ns).c_str(),
              static_cast<double>(counted.message_end_time_ns - counted.message_start_time_ns) * 1e-9);
  std::printf("  %-4s %-36s %-42s %10s\n", "id", "topic", "schema", "messages");
  for (const auto& [id, channel] : info.channels) {
    const auto schema = info.schemas.find(channel.schema_id);
    const auto count = counted.channel_message_counts.find(id);
    std::printf("  %-4u %-36s %-42s %10llu\n", id, channel.topic.c_str(),
                schema == info.schemas.end() ? "?" : (schema->second.name + " (" + schema->second.encoding + ")").c_str(),
                static_cast<unsigned long long>(count == counted.channel_message_counts.end() ? 0 : count->second));
  }
  std::printf("  CRCs: %u chunks checked%s\n", info.chunks_checked,
              info.summary ? ", summary and statistics checked" : ", no summary");
  for (const std::string& problem : info.problems) std::printf("  problem: %s\n", problem.c_str());
  if (!info.problems.empty()) return 1;
  std::printf("  %s\n", info.truncated ? "readable (truncated)" : "ok");
  return 0;
}

}  // namespace

int RunReplay(const std::vector<std::string>& argv) {
  const ParsedArgs args("replay", kOptions, argv);
  if (args.help()) {
    std::printf(
        "usage: astrodeck replay FILE.mcap [--rate R|max] [--topics LIST] [--start S] [--end S]\n"
        "                        [--wait S] [--readers N] [--domain N] [--dds-profile NAME]\n"
        "       astrodeck replay --info FILE.mcap\n\n"
        "Republishes a recording (astrodeck record) on its topics, with each topic's own QoS.\n"
        "A file a killed recorder left (FILE.mcap.part) replays up to its last whole chunk.\n\n%s",
        FormatOptions(kOptions).c_str());
    return 0;
  }
  if (args.positionals().size() != 1) throw UsageError("replay: expected one recording (FILE.mcap)");
  const std::string path = args.positionals()[0];
  if (args.Flag("info")) return PrintInfo(path);

  record::ReplayOptions options;
  if (const auto rate = args.Value("rate"); rate && *rate == "max") {
    options.rate = 0.0;
  } else {
    options.rate = args.Number("rate", 0.01, 1000.0, "").value_or(1.0);
  }
  std::string error;
  if (const auto topics = args.Value("topics")) {
    if (!record::ParseTopicList(*topics, &options.topics, &error)) throw UsageError("replay: --topics: " + error);
  }
  options.start_s = args.Number("start", 0.0, 1e9, " s").value_or(0.0);
  options.end_s = args.Number("end", 0.0, 1e9, " s").value_or(INFINITY);
  if (options.end_s <= options.start_s) throw UsageError("replay: --end must be after --start");
  options.wait_for_readers_s = args.Number("wait", 0.0, 60.0, " s").value_or(2.0);
  options.readers = static_cast<int>(args.Integer("readers", 0, 64).value_or(0));
  options.stop = &app::StopOnSignals();
  ProgressBar bar("replay", 0);
  std::unique_ptr<ProgressBar> sized;
  options.progress = [&](std::uint64_t done, std::uint64_t total) {
    if (total == 0) return;
    if (!sized) sized = std::make_unique<ProgressBar>("replay", static_cast<long>(total));
    sized->Update(static_cast<long>(done));
  };
  dds::ParticipantOptions participant_options;
  participant_options.domain_id = static_cast<std::uint32_t>(args.Integer("domain", 0, 232).value_or(0));
  participant_options.profile = args.Value("dds-profile").value_or(dds::kParticipantProfile);
  participant_options.name = "astrodeck-replay";
  const dds::Participant participant(participant_options);
  const record::ReplayResult result = record::Replay(path, participant, options);
  if (sized) sized->Finish();
  for (const std::string& warning : result.warnings) std::fprintf(stderr, "astrodeck replay: warning: %s\n", warning.c_str());
  if (!result.ok) throw Failure("replay: " + result.error);
  std::printf("replayed %llu messages from %s (%llu skipped)\n", static_cast<unsigned long long>(result.published),
              path.c_str(), static_cast<unsigned long long>(result.skipped));
  return 0;
}

}  // namespace astrodeck::cli
