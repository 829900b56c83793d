// Untyped writer and reader cores behind Writer<T> and Reader<T>; not for direct use.
#pragma once

#include <chrono>
#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include <fastdds/dds/topic/TypeSupport.hpp>

namespace eprosima::fastdds::dds {
class DataReader;
class DataWriter;
}  // namespace eprosima::fastdds::dds

namespace astrodeck::dds::detail {

class ParticipantCore;

// Counters kept by the endpoint listeners. Fast DDS reports these only through callbacks.
struct EndpointCounters {
  int matched = 0;                      // currently matched remote endpoints
  std::uint64_t deadline_missed = 0;    // offered (writer) or requested (reader) deadline
  std::uint64_t incompatible_qos = 0;   // remote endpoints refused for incompatible QoS
  std::uint64_t samples_lost = 0;       // reader only
  int alive_writers = 0;                // reader only: matched writers currently alive
  std::uint64_t liveliness_lost = 0;    // reader only: times a writer stopped asserting liveliness
};

// Where a sample came from, from its SampleInfo.
struct SampleMeta {
  std::int64_t source_unix_ns = 0;  // the writer's source timestamp: its system clock at write(), ns since 1970
  std::string writer_participant;   // the writer's GUID prefix (its participant), 24 hex digits
};

// A GUID prefix (12 octets) as 24 lower-case hex digits.
std::string GuidPrefixHex(const unsigned char* octets12);

class WriterCore {
 public:
  WriterCore(std::shared_ptr<ParticipantCore> participant, const std::string& topic_name,
             eprosima::fastdds::dds::TypeSupport type, const std::string& profile,
             const std::string& partition);
  ~WriterCore();
  WriterCore(const WriterCore&) = delete;
  WriterCore& operator=(const WriterCore&) = delete;

  bool Write(const void* sample);
  // Disposes the instance whose key fields `sample` holds (durable late joiners no longer get it).
  bool Dispose(const void* sample);
  bool WaitForMatched(std::chrono::milliseconds timeout, int count) const;
  bool WaitForAcknowledgments(std::chrono::milliseconds timeout) const;
  bool Durable() const;
  EndpointCounters counters() const;
  const std::string& topic_name() const { return topic_name_; }
  eprosima::fastdds::dds::DataWriter* native() const { return writer_; }

 private:
  class Listener;
  // Declared before writer_ and outliving it: Fast DDS may call the listener until the
  // DataWriter is deleted in ~WriterCore.
  std::shared_ptr<ParticipantCore> participant_;
  std::string topic_name_;
  std::string partition_;
  std::unique_ptr<Listener> listener_;
  eprosima::fastdds::dds::DataWriter* writer_ = nullptr;
};

class ReaderCore {
 public:
  // `heads` empty: the one topic `topic_name`. Otherwise `topic_name` names a per-head family
  // and the core reads HeadTopicName(topic_name, head) for each head, as one reader: samples,
  // unread counts and counters (matches, deadlines, liveliness) over all of them.
  ReaderCore(std::shared_ptr<ParticipantCore> participant, const std::string& topic_name,
             eprosima::fastdds::dds::TypeSupport type, const std::string& profile,
             const std::string& partition, const std::vector<std::string>& heads);
  ~ReaderCore();
  ReaderCore(const ReaderCore&) = delete;
  ReaderCore& operator=(const ReaderCore&) = delete;

  // Takes the next sample with valid data into `sample` (of the reader's type); false when
  // none is left. Dispose/unregister notifications are skipped. `meta`, when given, receives
  // where the sample came from.
  bool TakeNext(void* sample, SampleMeta* meta = nullptr);
  bool WaitForData(std::chrono::milliseconds timeout) const;
  bool WaitForMatched(std::chrono::milliseconds timeout, int count) const;
  std::uint64_t UnreadCount() const;
  EndpointCounters counters() const;
  // The deadline period of the reader's QoS profile, seconds; nullopt when it has none.
  std::optional<double> DeadlinePeriodSeconds() const;
  const std::string& topic_name() const { return topic_name_; }

 private:
  class Listener;
  std::shared_ptr<ParticipantCore> participant_;
  std::string topic_name_;
  std::string partition_;
  std::unique_ptr<Listener> listener_;  // outlives readers_, see WriterCore
  std::vector<eprosima::fastdds::dds::DataReader*> readers_;  // one, or one per head
  std::size_t next_ = 0;                                        // TakeNext's round robin
};

}  // namespace astrodeck::dds::detail
