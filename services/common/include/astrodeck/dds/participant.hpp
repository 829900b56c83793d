// A Fast DDS domain participant configured from the astrodeck XML QoS profiles.
//
// Ownership: Participant is a shared handle. The DomainParticipant lives until the last
// Participant copy and the last Writer/Reader created from it are gone, so destruction order
// between them never matters. Do not keep participants in static storage: Fast DDS' own
// singletons may be destroyed first at process exit.
#pragma once

#include <cstdint>
#include <memory>
#include <string>

#include "astrodeck/dds/topics.hpp"

namespace eprosima::fastdds::dds {
class DomainParticipant;
}  // namespace eprosima::fastdds::dds

namespace astrodeck::dds {

namespace detail {
class ParticipantCore;
}  // namespace detail

// The QoS file used when none is given: $ASTRODECK_QOS_FILE if set, else the source tree's
// config/qos/astrodeck_qos.xml.
std::string DefaultQosFile();

// Loads a Fast DDS XML profile file into the process-wide profile store. Loading the same
// path again is a no-op. Throws std::runtime_error if the file is missing or rejected.
void LoadQosProfiles(const std::string& xml_path);

// The discovery servers a participant of a discovery-server profile (kParticipantProfileDs)
// uses: "IP:PORT[;IP:PORT...]", the k-th entry being the server started with
// `fast-discovery-server -i k` (the format of Fast DDS' ROS_DISCOVERY_SERVER). The environment
// variable ASTRODECK_DISCOVERY_SERVER gives it to every process of a host (deploy/env).
inline constexpr const char* kDiscoveryServerEnv = "ASTRODECK_DISCOVERY_SERVER";

// DDS Security (Fast DDS' builtin PKI-DH, Access-Permissions and AES-GCM-GMAC plugins): the
// folder that deploy/security/make_security.sh made (or its copy on a host: the two CA
// certificates, governance.p7s, permissions.p7s and this identity's folder) and the identity
// the participant authenticates as ("fusion", "sensor-A1", ...). The environment variables
// give them to every process of a host (deploy/env, docs/security.md).
inline constexpr const char* kSecurityDirEnv = "ASTRODECK_SECURITY_DIR";
inline constexpr const char* kSecurityIdentityEnv = "ASTRODECK_SECURITY_IDENTITY";

struct ParticipantOptions {
  std::uint32_t domain_id = 0;
  std::string profile = kParticipantProfile;  // <participant profile_name=...>
  std::string qos_file;                       // empty: DefaultQosFile()
  std::string name;                           // shown by discovery tools; empty: profile's
  // For a discovery-server (CLIENT) profile; empty: $ASTRODECK_DISCOVERY_SERVER. A profile of
  // simple discovery refuses a server list (an operator who set one expects it to be used).
  std::string discovery_servers;
  // DDS Security; empty: $ASTRODECK_SECURITY_DIR / $ASTRODECK_SECURITY_IDENTITY. No folder: no
  // security (an identity alone is ignored). A folder without an identity is refused, as is
  // security with a discovery-server profile (Fast DDS 2.9 cannot combine them).
  std::string security_dir;
  std::string security_identity;
};

class Participant {
 public:
  // Loads options.qos_file and creates the participant. Throws std::runtime_error naming the
  // profile if the profile is unknown or Fast DDS refuses it.
  explicit Participant(const ParticipantOptions& options);

  std::uint32_t domain_id() const;
  const std::string& profile() const;
  eprosima::fastdds::dds::DomainParticipant* native() const;
  // This participant's GUID prefix, 24 lower-case hex digits: the writer identity that
  // readers see on every sample it publishes (ServiceStatus.participant_guid).
  std::string guid_prefix() const;
  // True when the participant runs with DDS Security (ParticipantOptions::security_*): then an
  // endpoint the identity's permissions do not grant cannot be created.
  bool secure() const;

  // For Writer and Reader.
  const std::shared_ptr<detail::ParticipantCore>& core() const { return core_; }

 private:
  std::shared_ptr<detail::ParticipantCore> core_;
};

}  // namespace astrodeck::dds
