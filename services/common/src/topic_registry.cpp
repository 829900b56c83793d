#include "astrodeck/dds/topic_registry.hpp"

#include <fastdds/rtps/common/SerializedPayload.h>

#include <cstring>
#include <iterator>

#include "astrodeck/dds/cdr.hpp"
#include "astrodeck/dds/reader.hpp"
#include "astrodeck/dds/types.hpp"
#include "astrodeck/dds/writer.hpp"

namespace astrodeck::dds {
namespace {

using eprosima::fastrtps::rtps::SerializedPayload_t;

template <typename T>
class TypedReader final : public AnyReader {
 public:
  TypedReader(const Participant& participant, const std::string& topic_name, const std::string& profile,
              const std::string& partition)
      : reader_(participant, topic_name, profile, partition) {}

  bool TakeSerialized(std::vector<std::uint8_t>* cdr, std::int64_t* source_unix_ns) override {
    std::optional<typename Reader<T>::Stamped> stamped = reader_.TakeOneStamped();
    if (!stamped) return false;
    if (source_unix_ns != nullptr) *source_unix_ns = stamped->source_unix_ns;
    T& sample = stamped->sample;
    const std::uint32_t size = type_.getSerializedSizeProvider(&sample)();
    SerializedPayload_t payload(size);
    if (!type_.serialize(&sample, &payload)) return false;  // cannot happen with a sized payload
    cdr->assign(payload.data, payload.data + payload.length);
    return true;
  }
  bool WaitForData(std::chrono::milliseconds timeout) const override { return reader_.WaitForData(timeout); }
  bool WaitForMatched(std::chrono::milliseconds timeout, int count) const override {
    return reader_.WaitForMatched(timeout, count);
  }
  const std::string& topic_name() const override { return reader_.topic_name(); }
  std::uint64_t SamplesLost() const override { return reader_.SamplesLostCount(); }

 private:
  Reader<T> reader_;
  typename TypeSupportFor<T>::type type_;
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
  const std::string& topic_name() const override { return writer_.topic_name(); }

 private:
  Writer<T> writer_;
  typename TypeSupportFor<T>::type type_;
};

template <typename T>
std::unique_ptr<AnyReader> MakeTypedReader(const Participant& participant, const std::string& topic_name,
                                           const std::string& profile, const std::string& partition) {
  return std::make_unique<TypedReader<T>>(participant, topic_name, profile, partition);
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
      Entry<msg::StarObservations>(topics::kStarObservations),
      Entry<msg::SensorAttitude>(topics::kSensorAttitude),
      Entry<msg::InstallationCalibration>(topics::kInstallationCalibration),
      Entry<msg::ShipAttitude>(topics::kShipAttitude),
      Entry<msg::RadarMountAttitude>(topics::kRadarMountAttitude),
      Entry<msg::ShipPosition>(topics::kShipPosition),
      Entry<msg::Weather>(topics::kWeather),
      Entry<msg::ReferenceAttitude>(topics::kReferenceAttitude),
      Entry<msg::ServiceStatus>(topics::kServiceStatus),
      Entry<msg::CalibrationCommand>(topics::kCalibrationCommand),
      Entry<msg::HeadAlignment>(topics::kHeadAlignment),
      Entry<msg::AngularRate>(topics::kAngularRate),
      Entry<msg::InstallationCalibration>(topics::kCalibrationCandidate),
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
