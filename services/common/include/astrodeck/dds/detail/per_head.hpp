// Checks shared by Reader<T> and Writer<T> for per-head topic families (TopicSpec::per_head);
// not for direct use. A mix-up is a programmer error, reported at the endpoint's creation.
#pragma once

#include <cstdint>
#include <stdexcept>
#include <string>
#include <vector>

#include "astrodeck/dds/topics.hpp"

namespace astrodeck::dds::detail {

// `heads`, after checking that `topic` is a per-head family and each head is one of
// AllHeadNames().
inline const std::vector<std::string>& RequirePerHead(const TopicSpec& topic, const std::vector<std::string>& heads) {
  if (!topic.per_head) throw std::logic_error(std::string(topic.name) + " is not a per-head topic: no head to give");
  if (heads.empty()) throw std::logic_error(std::string(topic.name) + ": no head given");
  const std::vector<std::string> all = AllHeadNames();
  for (const std::string& head : heads) {
    bool known = false;
    for (const std::string& name : all) known = known || name == head;
    if (!known) throw std::logic_error(std::string(topic.name) + ": '" + head + "' is not a head (A1..A8)");
  }
  return heads;
}

// The name of a topic that is not a per-head family (an endpoint on exactly that name).
inline const char* SingleTopicName(const TopicSpec& topic) {
  if (topic.per_head) {
    throw std::logic_error(std::string(topic.name) + " is a per-head topic family: give the head (ForHead)");
  }
  return topic.name;
}

}  // namespace astrodeck::dds::detail

namespace astrodeck::dds {

// The head a sample of a per-head family speaks for, from its `sensor_id` key ("A1".."A8"),
// or "" when the id is not a head (or T has no sensor_id).
template <typename T>
auto SampleHead(const T& sample, int) -> decltype(sample.sensor_id(), std::string()) {
  const std::uint32_t id = sample.sensor_id();
  if (id < 1 || id > kMaxSensorHeads) return {};
  return SensorIdName(static_cast<SensorId>(id));
}
template <typename T>
std::string SampleHead(const T&, long) {
  return {};
}
template <typename T>
std::string SampleHead(const T& sample) {
  return SampleHead(sample, 0);
}

}  // namespace astrodeck::dds
