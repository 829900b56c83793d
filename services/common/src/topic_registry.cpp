#include "astrodeck/dds/topic_registry.hpp"

#include <fastdds/rtps/common/SerializedPayload.h>

#include <algorithm>
#include <cstring>
#include <iterator>
#include <thread>

#include "astrodeck/dds/cdr.hpp"
#include "astrodeck/dds/detail/per_head.hpp"
#include "astrodeck/dds/reader.hpp"
#include "astrodeck/dds/types.hpp"
#include "astrodeck/dds/writer.hpp"

namespace astrodeck::dds {
namespace {

template <typename T>
class TypedReader final : public AnyReader {
 public:
  TypedReader(const Participant& participant, const std::string& topic_name, const std::string& profile,
              const std::string& partition, const std::vector<std::string>& heads)
      : reader_(participant, topic_name, profile, partition, heads) {}

  bool TakeSerialized(std::vector<std::uint8_t>* cdr, std::int64_t* source_unix_ns) override {
    std::optional<typename Reader<T>::Stamped> stamped = reader_.TakeOneStamped();
    if (!stamped) return false;
    if (source_unix_ns != nullptr) *source_unix_ns = stamped->source_unix_ns;
    *cdr = ToCdr(stamped->sample);
    return !cdr->empty();
  }
  bool WaitForData(std::chrono::milliseconds timeout) const override { return reader_.WaitForData(timeout); }
  bool WaitForMatched(std::chrono::milliseconds timeout, int count) const override {
    return reader_.WaitForMatched(timeout, count);
  }
  const std::string& topic_name() const override { return reader_.topic_name(); }
  std::uint64_t SamplesLost() const override { return reader_.SamplesLostCount(); }

 private:
  Reader<T> reader_;
};

template <typename T>
class TypedWriter final : public AnyWriter {
 public:
  TypedWriter(const Participant& participant, const std::string& topic_name, const std::string& profile,
              const std::string& partition)
      : writer_(participant, topic_name, profile, partition) {}

  bool WriteSerialized(const std::vector<std::uint8_t>& cdr, std::string* error) override {
    T sample;
    if (!FromCdr(cdr, &sample)) {
      if (error != nullptr) *error = writer_.topic_name() + ": " + std::to_string(cdr.size()) + " bytes are not a serialized sample";
      return false;
    }
    if (!writer_.Write(sample)) {
      if (error != nullptr) *error = writer_.topic_name() + ": write failed";
      return false;
    }
    return true;
  }
  bool WaitForMatched(std::chrono::milliseconds timeout, int count) const override {
    return writer_.WaitForMatched(timeout, count);
  }
  bool WaitForAcknowledgments(std::chrono::milliseconds timeout) override {
    return writer_.WaitForAcknowledgments(timeout);
  }
  bool Durable() const override { return writer_.Durable(); }
  const std::string& topic_name() const override { return writer_.topic_name(); }

 private:
  Writer<T> writer_;
};

// A per-head family's writer for tools that publish every head (a replayer, a relay): one
// writer per head (so that each head's readers match before the first sample), and each
// sample goes to the head its sensor_id names.
template <typename T>
class HeadRoutingWriter final : public AnyWriter {
 public:
  HeadRoutingWriter(const Participant& participant, const std::string& family, const std::string& profile,
                    const std::string& partition)
      : family_(family) {
    for (const std::string& head : AllHeadNames()) {
      heads_.push_back(head);
      writers_.push_back(std::make_unique<Writer<T>>(participant, HeadTopicName(family, head), profile, partition));
    }
  }

  bool WriteSerialized(const std::vector<std::uint8_t>& cdr, std::string* error) override {
    T sample;
    if (!FromCdr(cdr, &sample)) {
      if (error != nullptr) *error = family_ + ": " + std::to_string(cdr.size()) + " bytes are not a serialized sample";
      return false;
    }
    const std::string head = SampleHead(sample);
    for (std::size_t i = 0; i < heads_.size(); ++i) {
      if (heads_[i] != head) continue;
      if (writers_[i]->Write(sample)) return true;
      if (error != nullptr) *error = writers_[i]->topic_name() + ": write failed";
      return false;
    }
    if (error != nullptr) *error = family_ + ": sensor_id " + std::to_string(sample.sensor_id()) + " is not a head (1..8)";
    return false;
  }
  // At least `count` readers over all heads.
  bool WaitForMatched(std::chrono::milliseconds timeout, int count) const override {
    const auto deadline = std::chrono::steady_clock::now() + timeout;
    for (;;) {
      int matched = 0;
      for (const auto& writer : writers_) matched += writer->MatchedCount();
      if (matched >= count) return true;
      if (std::chrono::steady_clock::now() >= deadline) return false;
      std::this_thread::sleep_for(std::chrono::milliseconds(10));
    }
  }
  bool WaitForAcknowledgments(std::chrono::milliseconds timeout) override {
    const auto deadline = std::chrono::steady_clock::now() + timeout;
    bool all = true;
    for (const auto& writer : writers_) {
      const auto left = std::max(std::chrono::milliseconds(0), std::chrono::duration_cast<std::chrono::milliseconds>(
                                                                    deadline - std::chrono::steady_clock::now()));
      all = writer->WaitForAcknowledgments(left) && all;
    }
    return all;
  }
  bool Durable() const override { return writers_.front()->Durable(); }  // one profile for all heads
  const std::string& topic_name() const override { return family_; }

 private:
  std::string family_;
  std::vector<std::string> heads_;
  std::vector<std::unique_ptr<Writer<T>>> writers_;
};

template <typename T>
std::unique_ptr<AnyReader> MakeTypedReader(const Participant& participant, const std::string& topic_name,
                                           const std::string& profile, const std::string& partition) {
  return std::make_unique<TypedReader<T>>(participant, topic_name, profile, partition, std::vector<std::string>{});
}

template <typename T>
std::unique_ptr<AnyReader> MakeHeadsReader(const Participant& participant, const std::string& family,
                                           const std::string& profile, const std::string& partition) {
  return std::make_unique<TypedReader<T>>(participant, family, profile, partition, AllHeadNames());
}

template <typename T>
std::unique_ptr<AnyWriter> MakeHeadRoutingWriter(const Participant& participant, const std::string& family,
                                                 const std::string& profile, const std::string& partition) {
  return std::make_unique<HeadRoutingWriter<T>>(participant, family, profile, partition);
}

template <typename T>
std::unique_ptr<AnyWriter> MakeTypedWriter(const Participant& participant, const std::string& topic_name,
                                           const std::string& profile, const std::string& partition) {
  return std::make_unique<TypedWriter<T>>(participant, topic_name, profile, partition);
}

template <typename T>
std::string RegisteredTypeName() {
  const typename TypeSupportFor<T>::type support;
  return support.getName();
}

template <typename T>
TopicType Entry(const TopicSpec& topic) {
  return {&topic, &MakeTypedReader<T>, &MakeTypedWriter<T>, &RegisteredTypeName<T>};
}

// A per-head family: its readers hear every head, its writers route by sensor_id.
template <typename T>
TopicType HeadsEntry(const TopicSpec& topic) {
  return {&topic, &MakeHeadsReader<T>, &MakeHeadRoutingWriter<T>, &RegisteredTypeName<T>};
}

}  // namespace

std::unique_ptr<AnyReader> TopicType::MakeReader(const Participant& participant) const {
  return make_reader(participant, topic->name, topic->reader_profile, topic->partition);
}

std::unique_ptr<AnyWriter> TopicType::MakeWriter(const Participant& participant) const {
  return make_writer(participant, topic->name, topic->writer_profile, topic->partition);
}

const std::vector<TopicType>& TopicRegistry() {
  // The message type of each topic; the order and names are checked against kAll by tests.
  static const std::vector<TopicType> registry = {
      Entry<msg::RawImage>(topics::kRawImage),
      HeadsEntry<msg::StarObservations>(topics::kStarObservations),
      HeadsEntry<msg::SensorAttitude>(topics::kSensorAttitude),
      HeadsEntry<msg::InstallationCalibration>(topics::kInstallationCalibration),
      Entry<msg::ShipAttitude>(topics::kShipAttitude),
      Entry<msg::RadarMountAttitude>(topics::kRadarMountAttitude),
      Entry<msg::ShipPosition>(topics::kShipPosition),
      Entry<msg::Weather>(topics::kWeather),
      Entry<msg::ReferenceAttitude>(topics::kReferenceAttitude),
      Entry<msg::ServiceStatus>(topics::kServiceStatus),
      Entry<msg::CalibrationCommand>(topics::kCalibrationCommand),
      Entry<msg::HeadAlignment>(topics::kHeadAlignment),
      Entry<msg::AngularRate>(topics::kAngularRate),
      HeadsEntry<msg::InstallationCalibration>(topics::kCalibrationCandidate),
      Entry<msg::EarthOrientationSeries>(topics::kEarthOrientation),
  };
  static_assert(std::size(topics::kAll) == 15, "a topic was added to kAll: register its type here");
  return registry;
}

const TopicType* FindTopicType(std::string_view topic_name) {
  for (const TopicType& type : TopicRegistry()) {
    if (topic_name == type.topic->name) return &type;
  }
  return nullptr;
}

}  // namespace astrodeck::dds
