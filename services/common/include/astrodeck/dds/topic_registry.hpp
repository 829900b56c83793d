// Type-erased access to every topic in topics::kAll: any tool can subscribe to or publish
// every astrodeck topic without naming its message type (a relay, a recorder, a replayer, a
// monitor). Samples cross this interface as their serialized CDR bytes, exactly as on the
// wire: the 4-byte encapsulation header (representation id and options) followed by the
// XCDR1 body. This is what an MCAP recording stores with message encoding "cdr".
//
// The registry has one entry per topics::kAll entry, in the same order; the test
// TopicRegistry.CoversEveryTopicWithItsRegisteredType checks both and that each entry's
// type_name is the name of the type support it registers.
#pragma once

#include <chrono>
#include <cstdint>
#include <memory>
#include <string>
#include <string_view>
#include <vector>

#include "astrodeck/dds/participant.hpp"
#include "astrodeck/dds/topics.hpp"

namespace astrodeck::dds {

class AnyReader {
 public:
  virtual ~AnyReader() = default;
  // Takes the next sample, serialized, into *cdr (replacing its contents), and when
  // source_unix_ns is given the writer's source timestamp (ns since 1970). False when none.
  virtual bool TakeSerialized(std::vector<std::uint8_t>* cdr, std::int64_t* source_unix_ns = nullptr) = 0;
  // Samples the middleware reports lost before this reader saw them.
  virtual std::uint64_t SamplesLost() const = 0;
  virtual bool WaitForData(std::chrono::milliseconds timeout) const = 0;
  virtual bool WaitForMatched(std::chrono::milliseconds timeout, int count = 1) const = 0;
  virtual const std::string& topic_name() const = 0;
};

class AnyWriter {
 public:
  virtual ~AnyWriter() = default;
  // Deserializes `cdr` (as TakeSerialized gives it) and writes the sample. False with *error
  // set when the bytes are not a sample of this topic's type, or the write failed.
  virtual bool WriteSerialized(const std::vector<std::uint8_t>& cdr, std::string* error) = 0;
  virtual bool WaitForMatched(std::chrono::milliseconds timeout, int count = 1) const = 0;
  // Waits until every matched reliable reader acknowledged what was written.
  virtual bool WaitForAcknowledgments(std::chrono::milliseconds timeout) = 0;
  // Not VOLATILE: readers matched after a write still receive the last samples.
  virtual bool Durable() const = 0;
  virtual const std::string& topic_name() const = 0;
};

struct TopicType {
  const TopicSpec* topic = nullptr;
  // Endpoints of this topic's type on any topic name with any profile, in a DDS partition
  // ("" = the default; for example a recording replayed under a prefix). Throw
  // std::runtime_error as Reader/Writer do. For a per-head family (TopicSpec::per_head) the
  // name is the family's: the reader hears HeadTopicName(name, head) of every head, the
  // writer publishes each sample on its sensor_id's head (refusing an id that is no head).
  std::unique_ptr<AnyReader> (*make_reader)(const Participant& participant, const std::string& topic_name,
                                            const std::string& profile, const std::string& partition) = nullptr;
  std::unique_ptr<AnyWriter> (*make_writer)(const Participant& participant, const std::string& topic_name,
                                            const std::string& profile, const std::string& partition) = nullptr;
  // The name the type support registers (must equal topic->type_name).
  std::string (*registered_type_name)() = nullptr;

  // On the topic's own name, profiles and partition (raw images: the wildcard partition that
  // matches every head; per-head families: every head's topic). A recorder hears every head,
  // a replayer reaches every head's readers.
  std::unique_ptr<AnyReader> MakeReader(const Participant& participant) const;
  std::unique_ptr<AnyWriter> MakeWriter(const Participant& participant) const;
};

// Every topic of topics::kAll, in that order.
const std::vector<TopicType>& TopicRegistry();
// The entry of a topic name (e.g. "astrodeck/ship_attitude"), or nullptr.
const TopicType* FindTopicType(std::string_view topic_name);

}  // namespace astrodeck::dds
