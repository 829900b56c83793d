#include "astrodeck/record/recording.hpp"

#include <chrono>
#include <condition_variable>
#include <cstdio>
#include <deque>
#include <mutex>
#include <set>
#include <thread>

#include "idl_schemas.hpp"

namespace astrodeck::record {
namespace {

std::uint64_t NowUnixNs() {
  return static_cast<std::uint64_t>(
      std::chrono::duration_cast<std::chrono::nanoseconds>(std::chrono::system_clock::now().time_since_epoch())
          .count());
}

std::string Trim(const std::string& s) {
  const std::size_t a = s.find_first_not_of(" \t");
  if (a == std::string::npos) return {};
  const std::size_t b = s.find_last_not_of(" \t");
  return s.substr(a, b - a + 1);
}

}  // namespace

std::string ShortTopicName(const dds::TopicSpec& topic) {
  const std::string name = topic.name;
  const std::size_t slash = name.rfind('/');
  return slash == std::string::npos ? name : name.substr(slash + 1);
}

bool ParseTopicList(const std::string& list, std::vector<const dds::TopicType*>* topics, std::string* error) {
  const std::vector<dds::TopicType>& registry = dds::TopicRegistry();
  std::set<const dds::TopicType*> chosen;
  std::size_t start = 0;
  while (start <= list.size()) {
    const std::size_t comma = std::min(list.find(',', start), list.size());
    const std::string entry = Trim(list.substr(start, comma - start));
    start = comma + 1;
    if (entry.empty()) continue;
    if (entry == "all") {
      for (const dds::TopicType& type : registry) chosen.insert(&type);
      continue;
    }
    const dds::TopicType* found = nullptr;
    for (const dds::TopicType& type : registry) {
      if (entry == type.topic->name || entry == ShortTopicName(*type.topic)) found = &type;
    }
    if (found == nullptr) {
      std::string allowed = "all";
      for (const dds::TopicType& type : registry) allowed += ", " + ShortTopicName(*type.topic);
      *error = "unknown topic '" + entry + "'; allowed (comma-separated): " + allowed;
      return false;
    }
    chosen.insert(found);
  }
  if (chosen.empty()) {
    *error = "no topic given";
    return false;
  }
  topics->clear();
  for (const dds::TopicType& type : registry) {
    if (chosen.count(&type) > 0) topics->push_back(&type);
  }
  return true;
}

std::vector<const dds::TopicType*> TopicsWithoutImages() {
  std::vector<const dds::TopicType*> topics;
  for (const dds::TopicType& type : dds::TopicRegistry()) {
    if (std::string(type.topic->name) != dds::topics::kRawImage.name) topics.push_back(&type);
  }
  return topics;
}

TopicSchema SchemaFor(const dds::TopicSpec& topic) {
  TopicSchema schema;
  schema.name = topic.type_name;
  const std::size_t colons = schema.name.rfind("::");
  const std::string short_name = colons == std::string::npos ? schema.name : schema.name.substr(colons + 2);
  const std::string declaration = "struct " + short_name + " {";
  for (const msg_schema::IdlFile& file : msg_schema::IdlFiles()) {
    const std::string text = file.text;
    const std::size_t at = text.find(declaration);
    if (at == std::string::npos) continue;
    schema.idl = text;
    // The @key fields: "@key unsigned long sensor_id;" -> sensor_id, up to the struct's end.
    const std::size_t end = text.find("};", at);
    std::size_t key = text.find("@key", at);
    while (key != std::string::npos && key < end) {
      const std::size_t semicolon = text.find(';', key);
      const std::size_t name_start = text.find_last_of(" \t", semicolon) + 1;
      schema.keys.push_back(text.substr(name_start, semicolon - name_start));
      key = text.find("@key", semicolon);
    }
    // The file that defines the type (common.idl's types are in every flattened file).
    if (std::string(file.name) != "common.idl") break;
  }
  return schema;
}

std::map<std::string, std::string> ChannelMetadata(const dds::TopicSpec& topic, const TopicSchema& schema) {
  std::string keys;
  for (const std::string& key : schema.keys) keys += (keys.empty() ? "" : ",") + key;
  return {{"dds_type", topic.type_name},
          {"key", keys},
          {"writer_qos_profile", topic.writer_profile},
          {"reader_qos_profile", topic.reader_profile}};
}

// ---- Recorder -----------------------------------------------------------------------------

struct Recorder::Impl {
  struct Item {
    std::uint16_t channel = 0;
    std::uint64_t log_ns = 0;
    std::int64_t source_ns = 0;
    std::vector<std::uint8_t> cdr;
  };
  mcap::Writer* writer = nullptr;
  std::size_t max_queue_bytes = 0;
  std::vector<std::unique_ptr<dds::AnyReader>> readers;
  std::vector<std::uint16_t> channels;
  std::vector<std::string> topic_names;
  std::vector<std::thread> takers;
  std::thread writing;
  std::atomic<bool> stopping{false};
  bool writer_done = false;

  mutable std::mutex mutex;
  std::condition_variable ready;
  std::deque<Item> queue;
  std::size_t queued_bytes = 0;
  bool draining = false;
  RecorderStats stats;
  std::map<std::uint16_t, std::uint32_t> sequence;
  bool write_ok = true;

  void Take(std::size_t i) {
    dds::AnyReader& reader = *readers[i];
    while (!stopping.load()) {
      if (!reader.WaitForData(std::chrono::milliseconds(100))) continue;
      Item item;
      while (reader.TakeSerialized(&item.cdr, &item.source_ns)) {
        item.log_ns = NowUnixNs();
        item.channel = channels[i];
        std::lock_guard<std::mutex> lock(mutex);
        stats.bytes += item.cdr.size();
        if (queued_bytes + item.cdr.size() > max_queue_bytes) {
          ++stats.dropped;
          continue;
        }
        queued_bytes += item.cdr.size();
        queue.push_back(std::move(item));
        item = Item{};
        ready.notify_one();
      }
    }
  }

  void Write() {
    std::unique_lock<std::mutex> lock(mutex);
    auto last_flush = std::chrono::steady_clock::now();
    for (;;) {
      ready.wait_for(lock, std::chrono::milliseconds(200), [&] { return !queue.empty() || draining; });
      if (queue.empty() && draining) return;
      // A slow stream's open chunk reaches the file within a second (kill -9 loses no more).
      const auto now = std::chrono::steady_clock::now();
      if (now - last_flush >= std::chrono::seconds(1)) {
        last_flush = now;
        if (writer->has_open_chunk()) {
          lock.unlock();
          const bool ok = writer->Flush();
          lock.lock();
          write_ok = write_ok && ok;
        }
      }
      if (queue.empty()) continue;
      Item item = std::move(queue.front());
      queue.pop_front();
      queued_bytes -= item.cdr.size();
      const std::uint32_t seq = sequence[item.channel]++;
      lock.unlock();
      mcap::Message message;
      message.channel_id = item.channel;
      message.sequence = seq;
      message.log_time_ns = item.log_ns;
      message.publish_time_ns = item.source_ns > 0 ? static_cast<std::uint64_t>(item.source_ns) : item.log_ns;
      message.data = std::move(item.cdr);
      const bool ok = writer->Write(message);
      lock.lock();
      write_ok = write_ok && ok;
      if (ok) {
        ++stats.messages;
        ++stats.per_topic[topic_names[message.channel_id - channels.front()]];
      }
    }
  }
};

Recorder::Recorder(const dds::Participant& participant, const std::vector<const dds::TopicType*>& topics,
                   mcap::Writer* writer, std::size_t max_queue_bytes)
    : impl_(std::make_unique<Impl>()) {
  impl_->writer = writer;
  impl_->max_queue_bytes = max_queue_bytes;
  std::map<std::string, std::uint16_t> schema_ids;
  for (const dds::TopicType* type : topics) {
    const TopicSchema schema = SchemaFor(*type->topic);
    auto [it, added] = schema_ids.emplace(schema.name, 0);
    if (added) it->second = writer->AddSchema(schema.name, "omgidl", schema.idl);
    impl_->channels.push_back(
        writer->AddChannel(it->second, type->topic->name, "cdr", ChannelMetadata(*type->topic, schema)));
    impl_->topic_names.push_back(type->topic->name);
    impl_->readers.push_back(type->MakeReader(participant));
  }
  impl_->writing = std::thread([this] { impl_->Write(); });
  for (std::size_t i = 0; i < impl_->readers.size(); ++i) impl_->takers.emplace_back([this, i] { impl_->Take(i); });
}

Recorder::~Recorder() { Stop(); }

bool Recorder::Stop() {
  if (impl_->writer_done) return impl_->write_ok;
  impl_->stopping = true;
  for (std::thread& t : impl_->takers) t.join();
  impl_->takers.clear();
  {
    std::lock_guard<std::mutex> lock(impl_->mutex);
    impl_->draining = true;
    for (const auto& reader : impl_->readers) impl_->stats.lost += reader->SamplesLost();
  }
  impl_->ready.notify_one();
  impl_->writing.join();
  impl_->writer_done = true;
  return impl_->write_ok;
}

bool Recorder::ok() const {
  std::lock_guard<std::mutex> lock(impl_->mutex);
  return impl_->write_ok;
}

std::vector<std::string> Recorder::WaitForWriters(int count, std::chrono::milliseconds timeout) const {
  const auto deadline = std::chrono::steady_clock::now() + timeout;
  std::vector<std::string> short_of;
  for (const auto& reader : impl_->readers) {
    const auto left = std::max(std::chrono::milliseconds(0), std::chrono::duration_cast<std::chrono::milliseconds>(
                                                                 deadline - std::chrono::steady_clock::now()));
    if (!reader->WaitForMatched(left, count)) short_of.push_back(reader->topic_name());
  }
  return short_of;
}

RecorderStats Recorder::stats() const {
  std::lock_guard<std::mutex> lock(impl_->mutex);
  return impl_->stats;
}

// ---- Replay -------------------------------------------------------------------------------

namespace {

struct ReplayChannel {
  std::unique_ptr<dds::AnyWriter> writer;
  bool refused = false;  // warned once, never replayed
  bool primed = false;   // its first message was published (and waited for)
};

std::string FormatSeconds(double seconds) {
  char text[32];
  std::snprintf(text, sizeof text, "%g s", seconds);
  return text;
}

}  // namespace

ReplayResult Replay(const std::string& path, const dds::Participant& participant, const ReplayOptions& options) {
  ReplayResult result;
  std::unique_ptr<mcap::Reader> reader = mcap::Reader::Open(path, &result.error);
  if (reader == nullptr) return result;
  std::set<std::string> wanted;
  for (const dds::TopicType* type : options.topics) wanted.insert(type->topic->name);
  auto selected = [&](const std::string& topic) { return wanted.empty() || wanted.count(topic) > 0; };

  std::map<std::uint16_t, ReplayChannel> channels;
  auto open_channel = [&](const mcap::Channel& channel) -> ReplayChannel& {
    ReplayChannel& replay = channels[channel.id];
    if (replay.writer || replay.refused) return replay;
    const dds::TopicType* type = dds::FindTopicType(channel.topic);
    if (type == nullptr || channel.message_encoding != "cdr") {
      replay.refused = true;
      result.warnings.push_back("channel " + std::to_string(channel.id) + " (" + channel.topic + ", " +
                                channel.message_encoding + ") is not an astrodeck topic in CDR: not replayed");
      return replay;
    }
    replay.writer = type->MakeWriter(participant);
    return replay;
  };
  // Until one writer has matched a reader (up to `seconds`), then at most a second more for
  // the others (a participant's endpoints are discovered together; a topic nobody subscribes
  // to must not hold the replay for the whole wait).
  const auto wait_budget = std::chrono::duration_cast<std::chrono::milliseconds>(
      std::chrono::duration<double>(options.wait_for_readers_s));
  auto wait_for_readers = [&](double seconds) {
    const auto start = std::chrono::steady_clock::now();
    auto deadline = start + std::chrono::duration_cast<std::chrono::steady_clock::duration>(std::chrono::duration<double>(seconds));
    if (options.readers > 0) {  // every topic its readers, within the one budget
      for (auto& [id, channel] : channels) {
        if (!channel.writer) continue;
        const auto left = std::chrono::duration_cast<std::chrono::milliseconds>(deadline - std::chrono::steady_clock::now());
        if (!channel.writer->WaitForMatched(std::max(left, std::chrono::milliseconds(0)), options.readers)) {
          result.warnings.push_back(channel.writer->topic_name() + ": fewer than " + std::to_string(options.readers) +
                                    " reader(s) matched within " + FormatSeconds(options.wait_for_readers_s));
        }
      }
      return;
    }
    bool any = false;
    while (!any && std::chrono::steady_clock::now() < deadline) {
      for (auto& [id, channel] : channels) {
        if (channel.writer && channel.writer->WaitForMatched(std::chrono::milliseconds(0), 1)) any = true;
      }
      if (!any) std::this_thread::sleep_for(std::chrono::milliseconds(20));
    }
    if (!any) return;
    deadline = std::min(deadline, std::chrono::steady_clock::now() + std::chrono::seconds(1));
    for (auto& [id, channel] : channels) {
      if (!channel.writer) continue;
      const auto left = std::chrono::duration_cast<std::chrono::milliseconds>(deadline - std::chrono::steady_clock::now());
      if (left.count() > 0) channel.writer->WaitForMatched(left, 1);
    }
  };

  std::uint64_t total = 0;
  if (reader->ReadSummary()) {
    for (const auto& [id, channel] : reader->info().channels) {
      if (!selected(channel.topic)) continue;
      open_channel(channel);
      const auto count = reader->info().summary->channel_message_counts.find(id);
      if (count != reader->info().summary->channel_message_counts.end()) total += count->second;
    }
    wait_for_readers(options.wait_for_readers_s);
  }

  std::optional<std::uint64_t> first_log_ns;
  std::optional<std::uint64_t> first_replayed_ns;
  auto clock_start = std::chrono::steady_clock::now();
  std::size_t write_errors = 0;
  const bool ok = reader->ReadAll(
      [&](const mcap::Channel& channel, const mcap::Message& message) {
        if (options.stop != nullptr && options.stop->load()) return false;
        if (!first_log_ns) first_log_ns = message.log_time_ns;
        const double t_s = static_cast<double>(message.log_time_ns - std::min(message.log_time_ns, *first_log_ns)) * 1e-9;
        if (t_s > options.end_s) return false;
        if (t_s < options.start_s || !selected(channel.topic)) {
          ++result.skipped;
          return true;
        }
        const bool known = channels.count(channel.id) > 0;
        ReplayChannel& replay = open_channel(channel);
        if (replay.refused) {
          ++result.skipped;
          return true;
        }
        if (!known) {  // defined in the data only (no summary): let its readers match first
          const auto before = std::chrono::steady_clock::now();
          replay.writer->WaitForMatched(
              std::chrono::milliseconds(static_cast<long>(options.wait_for_readers_s * 1000.0)), 1);
          clock_start += std::chrono::steady_clock::now() - before;
        }
        if (!first_replayed_ns) {
          first_replayed_ns = message.log_time_ns;
          clock_start = std::chrono::steady_clock::now();
        }
        if (options.rate > 0.0 && message.log_time_ns > *first_replayed_ns) {
          const double due_s = static_cast<double>(message.log_time_ns - *first_replayed_ns) * 1e-9 / options.rate;
          std::this_thread::sleep_until(clock_start + std::chrono::duration_cast<std::chrono::steady_clock::duration>(
                                                          std::chrono::duration<double>(due_s)));
        }
        std::string error;
        if (replay.writer->WriteSerialized(message.data, &error)) {
          ++result.published;
          if (!replay.primed && wait_budget.count() > 0 && !replay.writer->Durable()) {
            // Its first message waits for every matched reader's acknowledgment (see
            // ReplayOptions); the time spent does not count against the recorded spacing.
            replay.primed = true;
            const auto before = std::chrono::steady_clock::now();
            if (!replay.writer->WaitForAcknowledgments(wait_budget)) {
              result.warnings.push_back(replay.writer->topic_name() + ": the first message was not acknowledged by every reader within " +
                                        FormatSeconds(options.wait_for_readers_s));
            }
            clock_start += std::chrono::steady_clock::now() - before;
          }
        } else if (++write_errors <= 5) {
          result.warnings.push_back(error);
        }
        if (options.progress) options.progress(result.published, total);
        return true;
      },
      &result.error);
  for (auto& [id, channel] : channels) {
    if (channel.writer) {
      channel.writer->WaitForAcknowledgments(std::chrono::milliseconds(static_cast<long>(options.drain_s * 1000.0)));
    }
  }
  result.info = reader->info();
  if (write_errors > 5) result.warnings.push_back(std::to_string(write_errors) + " messages could not be published");
  for (const std::string& problem : result.info.problems) result.warnings.push_back(path + ": " + problem);
  if (result.info.truncated) {
    result.warnings.push_back(path + " was not closed cleanly (a killed recorder): replayed up to byte " +
                              std::to_string(result.info.readable_bytes));
  }
  result.ok = ok;
  return result;
}

}  // namespace astrodeck::record
