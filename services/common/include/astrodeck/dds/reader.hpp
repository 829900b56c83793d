// Typed DataReader with QoS from an XML profile and a polling API: no user listener.
#pragma once

#include <chrono>
#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "astrodeck/dds/detail/endpoints.hpp"
#include "astrodeck/dds/detail/per_head.hpp"
#include "astrodeck/dds/participant.hpp"
#include "astrodeck/dds/topics.hpp"
#include "astrodeck/dds/types.hpp"

namespace astrodeck::dds {

// Receives samples of message type T from one topic. Samples queue in the reader's history
// (bounded by the profile's history depth) until taken.
template <typename T, typename PubSubT = typename TypeSupportFor<T>::type>
class Reader {
 public:
  // Throws std::runtime_error naming the topic and profile on failure. `partition`: the DDS
  // partition to subscribe in ("" = the default one; see SensorPartition in topics.hpp).
  // `heads` empty: the topic `topic_name`; otherwise `topic_name` is a per-head family and the
  // reader hears HeadTopicName(topic_name, head) of each head given.
  Reader(const Participant& participant, const std::string& topic_name,
         const std::string& profile, const std::string& partition = "",
         const std::vector<std::string>& heads = {})
      : core_(std::make_unique<detail::ReaderCore>(
            participant.core(), topic_name, eprosima::fastdds::dds::TypeSupport(new PubSubT()),
            profile, partition, heads)) {}
  // Uses the topic's name, reader profile and partition; a per-head family's every head.
  Reader(const Participant& participant, const TopicSpec& topic)
      : Reader(participant, topic.name, topic.reader_profile, topic.partition,
               topic.per_head ? AllHeadNames() : std::vector<std::string>{}) {}
  // The topic's name and reader profile in another partition (a head's: SensorPartition).
  Reader(const Participant& participant, const TopicSpec& topic, const std::string& partition)
      : Reader(participant, detail::SingleTopicName(topic), topic.reader_profile, partition) {}
  // Some heads of a per-head family (a fusion service's configured heads, a tool's one).
  Reader(const Participant& participant, const TopicSpec& topic, const std::vector<std::string>& heads)
      : Reader(participant, topic.name, topic.reader_profile, topic.partition, detail::RequirePerHead(topic, heads)) {}
  Reader(const Participant& participant, const TopicSpec& topic, const ForHead& head)
      : Reader(participant, topic, std::vector<std::string>{head.name}) {}

  // Takes every sample received so far, oldest first per instance.
  std::vector<T> TakeAll() {
    std::vector<T> samples;
    T sample;
    // Moving out is safe: deserialization assigns every member of `sample` again.
    while (core_->TakeNext(&sample)) samples.push_back(std::move(sample));
    return samples;
  }
  // A sample with the writer's source timestamp (its system clock at write(), ns since 1970;
  // for latency measurements between processes on one host) and the writer's participant
  // (GUID prefix, 24 hex digits; compare with Participant::guid_prefix and
  // ServiceStatus.participant_guid).
  struct Stamped {
    T sample;
    std::int64_t source_unix_ns = 0;
    std::string writer_participant;
  };
  std::vector<Stamped> TakeAllStamped() {
    std::vector<Stamped> samples;
    while (std::optional<Stamped> next = TakeOneStamped()) samples.push_back(std::move(*next));
    return samples;
  }
  // Takes one sample with its source timestamp and writer, if any.
  std::optional<Stamped> TakeOneStamped() {
    Stamped next;
    detail::SampleMeta meta;
    if (!core_->TakeNext(&next.sample, &meta)) return std::nullopt;
    next.source_unix_ns = meta.source_unix_ns;
    next.writer_participant = std::move(meta.writer_participant);
    return next;
  }
  // Takes one sample, if any.
  std::optional<T> TakeOne() {
    T sample;
    if (!core_->TakeNext(&sample)) return std::nullopt;
    return sample;
  }
  // Waits for at least one sample to take. True at once if one is already there.
  bool WaitForData(std::chrono::milliseconds timeout) const {
    return core_->WaitForData(timeout);
  }
  // WaitForData then TakeOne.
  std::optional<T> WaitAndTakeOne(std::chrono::milliseconds timeout) {
    if (!WaitForData(timeout)) return std::nullopt;
    return TakeOne();
  }

  // Waits until at least `count` writers are matched. False on timeout.
  bool WaitForMatched(std::chrono::milliseconds timeout, int count = 1) const {
    return core_->WaitForMatched(timeout, count);
  }
  int MatchedCount() const { return core_->counters().matched; }
  std::uint64_t UnreadCount() const { return core_->UnreadCount(); }
  std::uint64_t DeadlineMissedCount() const { return core_->counters().deadline_missed; }
  // The deadline of the reader's profile (config/qos/astrodeck_qos.xml), s; nullopt: none.
  std::optional<double> DeadlinePeriodSeconds() const { return core_->DeadlinePeriodSeconds(); }
  std::uint64_t IncompatibleQosCount() const { return core_->counters().incompatible_qos; }
  std::uint64_t SamplesLostCount() const { return core_->counters().samples_lost; }
  // Liveliness (profiles with a lease): writers alive now, and how often one was lost.
  int AliveWriterCount() const { return core_->counters().alive_writers; }
  std::uint64_t LivelinessLostCount() const { return core_->counters().liveliness_lost; }

  // The topic's name; a per-head family's name for a reader of its heads.
  const std::string& topic_name() const { return core_->topic_name(); }

 private:
  std::unique_ptr<detail::ReaderCore> core_;
};

}  // namespace astrodeck::dds
