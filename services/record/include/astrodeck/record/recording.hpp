// Recording the system's DDS topics into MCAP and replaying them (`astrodeck record`,
// `astrodeck replay`). Samples cross as their serialized CDR bytes (topic_registry.hpp), so
// nothing here knows a message type.
//
// WHAT A RECORDING HOLDS per topic (docs/recording.md has the whole layout):
//   schema:  name = the type's scoped name (astrodeck::msg::ShipAttitude), encoding
//            "omgidl", data = the self-contained IDL that defines it (common.idl flattened in);
//   channel: topic = the DDS topic name (astrodeck/ship_attitude), message encoding "cdr",
//            metadata {dds_type, key (the @key fields, comma-separated), writer_qos_profile,
//            reader_qos_profile} naming the profiles in config/qos/astrodeck_qos.xml;
//   message: the sample's CDR bytes with their 4-byte encapsulation header, log time = when
//            the recorder took it, publish time = its writer's source timestamp (ns since 1970).
#pragma once

#include <chrono>

#include <atomic>
#include <cstdint>
#include <functional>
#include <limits>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "astrodeck/dds/participant.hpp"
#include "astrodeck/dds/topic_registry.hpp"
#include "astrodeck/mcap/mcap.hpp"

namespace astrodeck::record {

// The topics of a comma-separated LIST: short names (raw_image, ship_attitude), full names
// (astrodeck/ship_attitude) or "all"; in registry order, each once. False with *error naming
// the unknown entry and the allowed names.
bool ParseTopicList(const std::string& list, std::vector<const dds::TopicType*>* topics, std::string* error);
// Every topic but raw_image: the small recordings (a night of attitude is megabytes).
std::vector<const dds::TopicType*> TopicsWithoutImages();
// "ship_attitude" for "astrodeck/ship_attitude".
std::string ShortTopicName(const dds::TopicSpec& topic);

struct TopicSchema {
  std::string name;  // astrodeck::msg::ShipAttitude
  std::string idl;   // self-contained OMG IDL; empty if no IDL file defines the type
  std::vector<std::string> keys;  // the @key fields of the type
};
TopicSchema SchemaFor(const dds::TopicSpec& topic);
std::map<std::string, std::string> ChannelMetadata(const dds::TopicSpec& topic, const TopicSchema& schema);

struct RecorderStats {
  std::uint64_t messages = 0;
  std::uint64_t bytes = 0;  // CDR bytes taken
  std::map<std::string, std::uint64_t> per_topic;
  std::uint64_t lost = 0;     // samples the middleware reports lost (the recorder fell behind)
  std::uint64_t dropped = 0;  // samples dropped because the write queue was full
};

// Subscribes to `topics` and writes every sample to `writer`: one thread per topic takes
// samples as they arrive into a queue (bounded by max_queue_bytes), one thread writes them.
class Recorder {
 public:
  // Throws std::runtime_error (from the DDS layer) when a reader cannot be created.
  Recorder(const dds::Participant& participant, const std::vector<const dds::TopicType*>& topics,
           mcap::Writer* writer, std::size_t max_queue_bytes = std::size_t{1} << 30);
  ~Recorder();
  Recorder(const Recorder&) = delete;
  Recorder& operator=(const Recorder&) = delete;

  // Stops taking, writes what is queued, and returns false if the writer failed (its error()).
  bool Stop();
  // False once a write failed (a full disk): the caller stops and reports the writer's error.
  bool ok() const;
  // Waits until every topic's reader has matched at least `count` writers (a per-head family:
  // over its heads). Empty when they all have within `timeout`; otherwise the names of the
  // topics short of them.
  std::vector<std::string> WaitForWriters(int count, std::chrono::milliseconds timeout) const;
  RecorderStats stats() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

struct ReplayOptions {
  double rate = 1.0;  // 1 = the original timing, 2 = twice as fast; 0 = as fast as possible
  std::vector<const dds::TopicType*> topics;  // empty: every topic in the file
  double start_s = 0.0;  // from the first message's log time
  double end_s = std::numeric_limits<double>::infinity();
  // Before the first message, wait up to this long for a topic's writer to match a reader,
  // then up to a second more for the others (samples published before discovery would be
  // lost to volatile readers). With `readers` > 0, until every replayed topic has that many
  // readers instead. Each volatile topic's first message then waits (as long again) for every
  // matched reader's acknowledgment: a reader the writer has matched may not have matched
  // the writer yet, and drops what arrives until it has (a durable topic's reader gets the
  // last sample when it matches). The clock restarts after it.
  double wait_for_readers_s = 2.0;
  int readers = 0;
  // After the last message, wait up to this long for reliable readers to acknowledge it.
  double drain_s = 2.0;
  const std::atomic<bool>* stop = nullptr;  // set (SIGINT): stop early
  std::function<void(std::uint64_t published, std::uint64_t total)> progress;  // total 0: unknown
};

struct ReplayResult {
  bool ok = false;
  std::string error;
  std::uint64_t published = 0;
  std::uint64_t skipped = 0;  // outside the topics or the time window
  std::vector<std::string> warnings;  // channels not replayed (unknown topic, not cdr) and file problems
  mcap::FileInfo info;
};

// Republishes the file's messages on their topics, with their original spacing divided by
// the rate. Writers use the topics' own QoS profiles.
ReplayResult Replay(const std::string& path, const dds::Participant& participant, const ReplayOptions& options);

}  // namespace astrodeck::record
