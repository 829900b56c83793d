// Typed DataWriter with QoS from an XML profile.
#pragma once

#include <chrono>
#include <cstdint>
#include <memory>
#include <string>

#include "astrodeck/dds/detail/endpoints.hpp"
#include "astrodeck/dds/detail/per_head.hpp"
#include "astrodeck/dds/participant.hpp"
#include "astrodeck/dds/topics.hpp"
#include "astrodeck/dds/types.hpp"

namespace astrodeck::dds {

// Publishes samples of message type T on one topic. Registers the type and creates the topic
// on first use in the participant. Every writer has an internal listener (Fast DDS 2.9.1
// crashes on a missed offered deadline without one) that keeps match and deadline counters.
template <typename T, typename PubSubT = typename TypeSupportFor<T>::type>
class Writer {
 public:
  // Throws std::runtime_error naming the topic and profile on failure. `partition`: the DDS
  // partition to publish in ("" = the default one; see SensorPartition in topics.hpp).
  Writer(const Participant& participant, const std::string& topic_name,
         const std::string& profile, const std::string& partition = "")
      : core_(std::make_unique<detail::WriterCore>(
            participant.core(), topic_name, eprosima::fastdds::dds::TypeSupport(new PubSubT()),
            profile, partition)) {}
  // Uses the topic's name, writer profile and partition (not for a per-head family: a
  // writer speaks for one head, ForHead).
  Writer(const Participant& participant, const TopicSpec& topic)
      : Writer(participant, detail::SingleTopicName(topic), topic.writer_profile, topic.partition) {}
  // The topic's name and writer profile in another partition (a head's: SensorPartition).
  Writer(const Participant& participant, const TopicSpec& topic, const std::string& partition)
      : Writer(participant, detail::SingleTopicName(topic), topic.writer_profile, partition) {}
  // A head's topic of a per-head family: HeadTopicName(topic.name, head.name).
  Writer(const Participant& participant, const TopicSpec& topic, const ForHead& head)
      : Writer(participant, HeadTopicName(topic.name, detail::RequirePerHead(topic, {head.name}).front()),
               topic.writer_profile, topic.partition) {}

  // False if Fast DDS refused the sample (e.g. a reliable history stayed full for the
  // profile's max_blocking_time).
  [[nodiscard]] bool Write(const T& sample) { return core_->Write(&sample); }
  // Disposes the instance with `sample`'s key: durable late joiners no longer receive it.
  [[nodiscard]] bool Dispose(const T& sample) { return core_->Dispose(&sample); }

  // Waits until at least `count` readers are matched. False on timeout.
  bool WaitForMatched(std::chrono::milliseconds timeout, int count = 1) const {
    return core_->WaitForMatched(timeout, count);
  }
  int MatchedCount() const { return core_->counters().matched; }
  // Blocks until every matched reliable reader acknowledged all samples written so far, or
  // the timeout passes. Call before exiting: asynchronous writers send from a background
  // thread, and samples still queued when the participant is deleted are lost.
  bool WaitForAcknowledgments(std::chrono::milliseconds timeout) const {
    return core_->WaitForAcknowledgments(timeout);
  }
  // Durability other than VOLATILE: a reader matched later still gets the last samples.
  bool Durable() const { return core_->Durable(); }
  std::uint64_t DeadlineMissedCount() const { return core_->counters().deadline_missed; }
  std::uint64_t IncompatibleQosCount() const { return core_->counters().incompatible_qos; }

  const std::string& topic_name() const { return core_->topic_name(); }
  eprosima::fastdds::dds::DataWriter* native() const { return core_->native(); }

 private:
  std::unique_ptr<detail::WriterCore> core_;
};

}  // namespace astrodeck::dds
