// astrodeck record: every sample of the chosen DDS topics into an MCAP file
// (docs/recording.md), until SIGINT/SIGTERM or --duration.
#include <chrono>
#include <cstdio>
#include <thread>

#include "astrodeck/app/program.hpp"
#include "astrodeck/record/recording.hpp"
#include "commands.hpp"

namespace astrodeck::cli {
namespace {

const std::vector<OptionSpec> kOptions = {
    {"out", "FILE.mcap", "the recording (required; never overwritten; PATH.part until closed)"},
    {"topics", "LIST", "comma-separated topics (short names: ship_attitude,star_observations) or all; "
                       "default all. Without raw_image a night is megabytes, not gigabytes"},
    {"no-images", "", "every topic but raw_image (the easy small recording)"},
    {"compression", "zstd|none", "chunk compression, default zstd (level 1)"},
    {"duration", "S", "stop after S seconds (0.1..604800); default: at SIGINT or SIGTERM"},
    {"wait-for-writers", "N", "before going on, wait up to 30 s until every topic has N matched writers\n"
                              "(1..100; a per-head topic counts its heads' writers), then say so on stderr"},
    {"domain", "N", "DDS domain id (0..232), default 0"},
    {"dds-profile", "NAME", "participant profile, default astrodeck_participant"},
};

std::string Megabytes(std::uint64_t bytes) {
  char text[32];
  std::snprintf(text, sizeof text, "%.1f MB", static_cast<double>(bytes) / 1e6);
  return text;
}

}  // namespace

int RunRecord(const std::vector<std::string>& argv) {
  const ParsedArgs args("record", kOptions, argv);
  if (args.help()) {
    std::printf(
        "usage: astrodeck record --out FILE.mcap [--topics LIST | --no-images] [--compression zstd|none]\n"
        "                        [--duration S] [--wait-for-writers N] [--domain N] [--dds-profile NAME]\n\n"
        "Records every sample of the topics as MCAP (omgidl schemas, CDR messages): replay it\n"
        "with `astrodeck replay`, open it in Foxglove. SIGINT or SIGTERM closes the file cleanly;\n"
        "after kill -9 FILE.mcap.part holds everything but the last chunk.\n\n%s",
        FormatOptions(kOptions).c_str());
    return 0;
  }
  if (!args.positionals().empty()) throw UsageError("record: unexpected argument '" + args.positionals()[0] + "'");
  const std::string out = args.Required("out");
  std::vector<const dds::TopicType*> topics;
  std::string error;
  if (args.Flag("no-images")) {
    if (args.Value("topics")) throw UsageError("record: --no-images and --topics exclude each other");
    topics = record::TopicsWithoutImages();
  } else if (!record::ParseTopicList(args.Value("topics").value_or("all"), &topics, &error)) {
    throw UsageError("record: --topics: " + error);
  }
  mcap::WriterOptions writer_options;
  if (const auto compression = args.Value("compression")) {
    if (!mcap::ParseCompression(*compression, &writer_options.compression)) {
      throw UsageError("record: --compression '" + *compression + "': allowed zstd, none");
    }
  }
  const std::optional<double> duration_s = args.Number("duration", 0.1, 604800.0, " s");
  dds::ParticipantOptions options;
  options.domain_id = static_cast<std::uint32_t>(args.Integer("domain", 0, 232).value_or(0));
  options.profile = args.Value("dds-profile").value_or(dds::kParticipantProfile);
  options.name = "astrodeck-record";

  const std::optional<long long> wait_for_writers = args.Integer("wait-for-writers", 1, 100);
  const std::atomic<bool>& stop = app::StopOnSignals();
  std::unique_ptr<mcap::Writer> writer = mcap::Writer::Open(out, writer_options, &error);
  if (writer == nullptr) throw Failure("record: " + error);
  const dds::Participant participant(options);
  record::Recorder recorder(participant, topics, writer.get());
  std::fprintf(stderr, "astrodeck record: %zu topic(s) on domain %u into %s.part%s\n", topics.size(),
               options.domain_id, out.c_str(), duration_s ? "" : " (SIGINT or SIGTERM to stop)");
  if (wait_for_writers) {
    // For scripts and tests that start the writers' traffic only once the recorder hears it.
    const std::vector<std::string> short_of =
        recorder.WaitForWriters(static_cast<int>(*wait_for_writers), std::chrono::seconds(30));
    if (short_of.empty()) {
      std::fprintf(stderr, "astrodeck record: every topic has %lld matched writer(s)\n", *wait_for_writers);
    } else {
      std::string names;
      for (const std::string& name : short_of) names += (names.empty() ? "" : ", ") + name;
      std::fprintf(stderr, "astrodeck record: warning: fewer than %lld matched writers after 30 s on %s; recording anyway\n",
                   *wait_for_writers, names.c_str());
    }
  }
  const auto start = std::chrono::steady_clock::now();
  auto last_report = start;
  while (!stop.load()) {
    const auto now = std::chrono::steady_clock::now();
    const double elapsed_s = std::chrono::duration<double>(now - start).count();
    if (duration_s && elapsed_s >= *duration_s) break;
    if (!recorder.ok()) break;  // a write failed (disk full): stop, say so below
    if (now - last_report >= std::chrono::seconds(5)) {
      last_report = now;
      const record::RecorderStats stats = recorder.stats();
      std::fprintf(stderr, "astrodeck record: %.0f s, %llu messages, %s\n", elapsed_s,
                   static_cast<unsigned long long>(stats.messages), Megabytes(writer->bytes_written()).c_str());
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  const bool written = recorder.Stop();
  const record::RecorderStats stats = recorder.stats();
  if (!written || !writer->Close()) {
    throw Failure("record: " + writer->error() + " (what was written is in " + out + ".part)");
  }
  std::printf("recorded %llu messages (%s of samples, file %s) into %s\n",
              static_cast<unsigned long long>(stats.messages), Megabytes(stats.bytes).c_str(),
              Megabytes(writer->bytes_written()).c_str(), out.c_str());
  for (const auto& [topic, count] : stats.per_topic) {
    std::printf("  %-36s %llu\n", topic.c_str(), static_cast<unsigned long long>(count));
  }
  if (stats.lost > 0 || stats.dropped > 0) {
    std::fprintf(stderr, "astrodeck record: warning: %llu samples lost by DDS, %llu dropped (write queue full)\n",
                 static_cast<unsigned long long>(stats.lost), static_cast<unsigned long long>(stats.dropped));
  }
  return 0;
}

}  // namespace astrodeck::cli
