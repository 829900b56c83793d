// A message from its serialized CDR bytes (the 4-byte encapsulation header, then the XCDR1
// body): the form AnyReader::TakeSerialized gives, the wire carries and an MCAP recording
// stores (message encoding "cdr"). One place for the type-support call, so tools and tests
// that read recordings never repeat it.
#pragma once

#include <fastdds/rtps/common/SerializedPayload.h>

#include <cstdint>
#include <cstring>
#include <vector>

#include "astrodeck/dds/types.hpp"

namespace astrodeck::dds {

// False when the bytes are not a sample of T (too short, or the body does not parse).
template <typename T>
bool FromCdr(const std::vector<std::uint8_t>& cdr, T* sample) {
  if (cdr.size() < 4) return false;
  eprosima::fastrtps::rtps::SerializedPayload_t payload(static_cast<std::uint32_t>(cdr.size()));
  std::memcpy(payload.data, cdr.data(), cdr.size());
  payload.length = static_cast<std::uint32_t>(cdr.size());
  typename TypeSupportFor<T>::type type;
  // Too short a body makes fastcdr throw inside deserialize; the generated code reports it
  // as false.
  return type.deserialize(&payload, sample);
}

// The serialized bytes of `sample` (what FromCdr reads back).
template <typename T>
std::vector<std::uint8_t> ToCdr(const T& sample) {
  typename TypeSupportFor<T>::type type;
  // The generated size provider and serializer take void* but only read the sample (a copy
  // of a 2 MiB image per recorded frame would be the alternative).
  void* data = const_cast<T*>(&sample);
  eprosima::fastrtps::rtps::SerializedPayload_t payload(type.getSerializedSizeProvider(data)());
  if (!type.serialize(data, &payload)) return {};  // cannot happen with a sized payload
  return std::vector<std::uint8_t>(payload.data, payload.data + payload.length);
}

}  // namespace astrodeck::dds
