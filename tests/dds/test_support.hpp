// Helpers shared by the DDS tests: a per-process domain id and a child process that is
// always killed and reaped.
#pragma once

#include <unistd.h>

#include <fastdds/dds/topic/TopicDataType.hpp>

#include <cstdint>
#include <cstring>
#include <string>
#include <vector>

#include "astrodeck/dds/participant.hpp"
#include "astrodeck/testing/child_process.hpp"

namespace astrodeck::dds::test {

// astrodeck_dds_echo republishes what it reads on topic T under kEchoPrefix + T.
inline constexpr const char* kEchoPrefix = "echo/";

// A type support that claims another type's name but sends whatever bytes it is given (a
// std::vector<std::uint8_t> holding the whole serialized sample, encapsulation included): the
// broken or hostile writer. Keyed like our types whose first member is an unsigned long @key:
// that value big-endian in a 16-byte hash, as the generated code computes it.
class RawBytesType : public eprosima::fastdds::dds::TopicDataType {
 public:
  RawBytesType(const std::string& type_name, std::uint32_t max_bytes) {
    setName(type_name.c_str());
    m_typeSize = max_bytes;
    m_isGetKeyDefined = true;
  }
  bool serialize(void* data, eprosima::fastrtps::rtps::SerializedPayload_t* payload) override {
    const auto* bytes = static_cast<const std::vector<std::uint8_t>*>(data);
    if (bytes->size() > payload->max_size) return false;
    std::memcpy(payload->data, bytes->data(), bytes->size());
    payload->length = static_cast<std::uint32_t>(bytes->size());
    payload->encapsulation = CDR_LE;
    return true;
  }
  bool deserialize(eprosima::fastrtps::rtps::SerializedPayload_t*, void*) override { return false; }
  std::function<std::uint32_t()> getSerializedSizeProvider(void* data) override {
    return [data] { return static_cast<std::uint32_t>(static_cast<const std::vector<std::uint8_t>*>(data)->size()); };
  }
  void* createData() override { return new std::vector<std::uint8_t>(); }
  void deleteData(void* data) override { delete static_cast<std::vector<std::uint8_t>*>(data); }
  bool getKey(void* data, eprosima::fastrtps::rtps::InstanceHandle_t* handle, bool) override {
    const auto* bytes = static_cast<const std::vector<std::uint8_t>*>(data);
    for (int i = 0; i < 16; ++i) handle->value[i] = 0;
    for (std::size_t i = 0; i < 4 && 4 + 3 - i < bytes->size(); ++i) handle->value[i] = (*bytes)[4 + 3 - i];
    return true;
  }
};

// Domain ids 10..199, from the pid, so that test processes running in parallel (ctest -j)
// do not discover each other. Stays below Fast DDS' port limit (domain id <= 232).
inline std::uint32_t TestDomainId() {
  return 10 + static_cast<std::uint32_t>(::getpid()) % 190;
}

// Options of a test participant: shared memory only, on `domain`, with the project's QoS
// file (the including test defines ASTRODECK_TEST_QOS_FILE).
#ifdef ASTRODECK_TEST_QOS_FILE
inline ParticipantOptions LocalParticipantOptions(std::uint32_t domain) {
  ParticipantOptions options;
  options.domain_id = domain;
  options.profile = kParticipantProfileLocal;
  options.qos_file = ASTRODECK_TEST_QOS_FILE;
  return options;
}
#endif

using ChildProcess = ::astrodeck::testing::ChildProcess;

}  // namespace astrodeck::dds::test
