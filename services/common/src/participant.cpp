#include "astrodeck/dds/participant.hpp"

#include <algorithm>
#include <condition_variable>
#include <cstdlib>
#include <ctime>
#include <filesystem>
#include <fstream>
#include <map>
#include <mutex>
#include <set>
#include <stdexcept>
#include <utility>

#include <fastdds/dds/domain/DomainParticipant.hpp>
#include <fastdds/dds/domain/DomainParticipantFactory.hpp>
#include <fastdds/dds/domain/qos/DomainParticipantQos.hpp>
#include <fastdds/dds/publisher/DataWriter.hpp>
#include <fastdds/dds/publisher/DataWriterListener.hpp>
#include <fastdds/dds/publisher/Publisher.hpp>
#include <fastdds/dds/publisher/qos/PublisherQos.hpp>
#include <fastdds/dds/publisher/qos/DataWriterQos.hpp>
#include <fastdds/dds/subscriber/DataReader.hpp>
#include <fastdds/dds/subscriber/DataReaderListener.hpp>
#include <fastdds/dds/subscriber/SampleInfo.hpp>
#include <fastdds/dds/subscriber/Subscriber.hpp>
#include <fastdds/dds/subscriber/qos/SubscriberQos.hpp>
#include <fastdds/dds/subscriber/qos/DataReaderQos.hpp>
#include <fastdds/dds/topic/Topic.hpp>
#include <fastdds/rtps/attributes/ServerAttributes.h>

#include "astrodeck/dds/detail/endpoints.hpp"
#include "astrodeck/dds/security_check.hpp"
#include "astrodeck/dds/topics.hpp"

namespace astrodeck::dds {

namespace fdds = eprosima::fastdds::dds;
using eprosima::fastrtps::types::ReturnCode_t;

namespace {

[[noreturn]] void Fail(const std::string& what) {
  throw std::runtime_error("astrodeck::dds: " + what);
}

bool Ok(const ReturnCode_t& rc) { return rc == ReturnCode_t::RETCODE_OK; }

// Waits on `cv` until `done()` or the timeout; `done` is evaluated under `mutex`.
template <typename Done>
bool WaitUntil(std::mutex& mutex, std::condition_variable& cv,
               std::chrono::milliseconds timeout, Done done) {
  std::unique_lock<std::mutex> lock(mutex);
  return cv.wait_for(lock, timeout, done);
}

}  // namespace

std::string DefaultQosFile() {
  if (const char* env = std::getenv("ASTRODECK_QOS_FILE"); env != nullptr && *env != '\0') {
    return env;
  }
  return ASTRODECK_DEFAULT_QOS_FILE;
}

void LoadQosProfiles(const std::string& xml_path) {
  // Fast DDS keeps profiles process-wide; remember what is loaded so that every participant
  // can name its file without re-parsing it.
  static std::mutex mutex;
  static std::set<std::string> loaded;

  std::error_code ec;
  const std::string key = std::filesystem::weakly_canonical(xml_path, ec).string();
  std::lock_guard<std::mutex> lock(mutex);
  if (loaded.count(key) != 0) return;
  if (!std::ifstream(xml_path).good()) Fail("QoS profile file not readable: '" + xml_path + "'");
  if (!Ok(fdds::DomainParticipantFactory::get_instance()->load_XML_profiles_file(xml_path))) {
    Fail("Fast DDS rejected QoS profile file '" + xml_path + "' (see its log for the line)");
  }
  loaded.insert(key);
}

namespace detail {

std::string GuidPrefixHex(const unsigned char* octets12) {
  static const char kHex[] = "0123456789abcdef";
  std::string text(24, '0');
  for (int i = 0; i < 12; ++i) {
    text[2 * i] = kHex[octets12[i] >> 4];
    text[2 * i + 1] = kHex[octets12[i] & 0xF];
  }
  return text;
}

// A discovery-server (CLIENT) profile takes its servers from the options or the environment;
// a simple-discovery profile refuses them.
void ApplyDiscoveryServers(const ParticipantOptions& options, fdds::DomainParticipantQos* qos) {
  std::string servers = options.discovery_servers;
  std::string origin = "ParticipantOptions::discovery_servers";
  if (servers.empty()) {
    if (const char* env = std::getenv(kDiscoveryServerEnv); env != nullptr) servers = env;
    origin = std::string("$") + kDiscoveryServerEnv;
  }
  auto& discovery = qos->wire_protocol().builtin.discovery_config;
  const bool client = discovery.discoveryProtocol == eprosima::fastrtps::rtps::DiscoveryProtocol_t::CLIENT;
  if (!client) {
    if (!servers.empty()) {
      Fail(origin + " is set ('" + servers + "') but participant profile '" + options.profile +
           "' uses simple (multicast) discovery; use profile '" + kParticipantProfileDs +
           "' for discovery servers, or unset it");
    }
    return;
  }
  if (servers.empty()) {
    Fail("participant profile '" + options.profile + "' discovers through discovery servers: set " +
         kDiscoveryServerEnv + "=IP:PORT[;IP:PORT] (the k-th is `fast-discovery-server -i k -l IP -p PORT`)");
  }
  eprosima::fastdds::rtps::RemoteServerList_t list;
  if (!eprosima::fastdds::rtps::load_environment_server_info(servers, list) || list.empty()) {
    Fail(origin + " = '" + servers + "' is not a list of IPv4:PORT separated by ';' (e.g. 10.0.0.3:11811)");
  }
  discovery.m_DiscoveryServers = list;
}

// DDS Security: the builtin plugins with the files of `dir` for `identity`. Every file is
// checked first, so that a missing one is named (Fast DDS would only say that the
// participant could not be created).
bool ApplySecurity(const ParticipantOptions& options, fdds::DomainParticipantQos* qos) {
  auto from_env = [](const std::string& value, const char* name) {
    if (!value.empty()) return value;
    const char* env = std::getenv(name);
    return std::string(env == nullptr ? "" : env);
  };
  const std::string dir = from_env(options.security_dir, kSecurityDirEnv);
  const std::string identity = from_env(options.security_identity, kSecurityIdentityEnv);
  // The folder turns security on; an identity alone does nothing (the units' env files name
  // each service's identity whether or not the host's astrodeck.env enables security).
  if (dir.empty()) return false;
  if (identity.empty()) {
    Fail(std::string("DDS Security is on (") + kSecurityDirEnv + "=" + dir + ") but no identity is given: set " +
         kSecurityIdentityEnv + " (e.g. fusion, sensor-A1; the folders in " + dir + ")");
  }
  if (qos->wire_protocol().builtin.discovery_config.discoveryProtocol != eprosima::fastrtps::rtps::DiscoveryProtocol_t::SIMPLE) {
    Fail("participant profile '" + options.profile +
         "' uses a discovery server, which Fast DDS 2.9 cannot combine with DDS Security (2.10 can): use a "
         "simple-discovery profile such as '" + kParticipantProfile + "' with security");
  }
  const std::string base = std::filesystem::absolute(dir).string();
  const std::pair<const char*, std::string> files[] = {
      {"dds.sec.auth.builtin.PKI-DH.identity_ca", base + "/identity_ca.pem"},
      {"dds.sec.auth.builtin.PKI-DH.identity_certificate", base + "/" + identity + "/cert.pem"},
      {"dds.sec.auth.builtin.PKI-DH.private_key", base + "/" + identity + "/key.pem"},
      {"dds.sec.access.builtin.Access-Permissions.permissions_ca", base + "/permissions_ca.pem"},
      {"dds.sec.access.builtin.Access-Permissions.governance", base + "/governance.p7s"},
      {"dds.sec.access.builtin.Access-Permissions.permissions", base + "/permissions.p7s"},
  };
  for (const auto& [property, path] : files) {
    if (!std::ifstream(path).good()) {
      Fail("DDS Security file not readable: '" + path + "' (identity '" + identity + "' in " + dir +
           "; make it with deploy/security/make_security.sh)");
    }
  }
  SecurityFiles check;
  check.identity_ca = files[0].second;
  check.identity_certificate = files[1].second;
  check.permissions_ca = files[3].second;
  check.governance = files[4].second;
  check.permissions = files[5].second;
  if (const std::string problem = CheckSecurityFiles(check, static_cast<long long>(std::time(nullptr))); !problem.empty()) {
    Fail("DDS Security refused for identity '" + identity + "': " + problem);
  }
  auto& properties = qos->properties().properties();
  properties.emplace_back("dds.sec.auth.plugin", "builtin.PKI-DH");
  properties.emplace_back("dds.sec.access.plugin", "builtin.Access-Permissions");
  properties.emplace_back("dds.sec.crypto.plugin", "builtin.AES-GCM-GMAC");
  for (const auto& [property, path] : files) properties.emplace_back(property, "file://" + path);
  return true;
}

// Owns the DomainParticipant, a Publisher and a Subscriber per partition, and the topics. Writers and
// readers hold a shared_ptr to it, so it is destroyed after all of them.
class ParticipantCore {
 public:
  explicit ParticipantCore(const ParticipantOptions& options)
      : domain_id_(options.domain_id), profile_(options.profile) {
    LoadQosProfiles(options.qos_file.empty() ? DefaultQosFile() : options.qos_file);
    auto* factory = fdds::DomainParticipantFactory::get_instance();
    fdds::DomainParticipantQos qos;
    if (!Ok(factory->get_participant_qos_from_profile(profile_, qos))) {
      Fail("participant profile '" + profile_ + "' not found in the loaded QoS profiles");
    }
    if (!options.name.empty()) qos.name(options.name);
    ApplyDiscoveryServers(options, &qos);
    secure_ = ApplySecurity(options, &qos);
    participant_ = factory->create_participant(domain_id_, qos);
    if (participant_ == nullptr) {
      Fail("cannot create participant with profile '" + profile_ + "' on domain " + std::to_string(domain_id_) +
           (secure_ ? " with DDS Security: a certificate, the governance or the permissions were refused (expired, "
                      "not signed by the CA, or no grant for this identity); Fast DDS's log above names the check"
                    : ""));
    }
  }

  ~ParticipantCore() { Destroy(); }
  ParticipantCore(const ParticipantCore&) = delete;
  ParticipantCore& operator=(const ParticipantCore&) = delete;

  // Registers `type` (once per name) and returns the topic `name`, created on first use.
  fdds::Topic* EnsureTopic(const std::string& name, fdds::TypeSupport type) {
    std::lock_guard<std::mutex> lock(mutex_);
    const std::string type_name = type.get_type_name();
    if (auto it = topics_.find(name); it != topics_.end()) {
      if (it->second->get_type_name() != type_name) {
        Fail("topic '" + name + "' already exists with type '" + it->second->get_type_name() +
             "', not '" + type_name + "'");
      }
      return it->second;
    }
    if (participant_->find_type(type_name).empty() && !Ok(type.register_type(participant_))) {
      Fail("cannot register type '" + type_name + "' for topic '" + name + "'");
    }
    fdds::Topic* topic = participant_->create_topic(name, type_name, fdds::TOPIC_QOS_DEFAULT);
    if (topic == nullptr) Fail("cannot create topic '" + name + "' of type '" + type_name + "'");
    topics_.emplace(name, topic);
    return topic;
  }

  fdds::DomainParticipant* participant() const { return participant_; }
  // The publisher / subscriber of a DDS partition ("" = the default partition), created on
  // first use: partitions are a Publisher / Subscriber QoS in DDS, so endpoints of different
  // partitions need their own.
  fdds::Publisher* PublisherFor(const std::string& partition) {
    std::lock_guard<std::mutex> lock(mutex_);
    fdds::Publisher*& publisher = publishers_[partition];
    if (publisher == nullptr) {
      fdds::PublisherQos qos = fdds::PUBLISHER_QOS_DEFAULT;
      if (!partition.empty()) qos.partition().push_back(partition.c_str());
      publisher = participant_->create_publisher(qos);
      if (publisher == nullptr) Fail("cannot create a publisher for partition '" + partition + "'");
    }
    return publisher;
  }
  fdds::Subscriber* SubscriberFor(const std::string& partition) {
    std::lock_guard<std::mutex> lock(mutex_);
    fdds::Subscriber*& subscriber = subscribers_[partition];
    if (subscriber == nullptr) {
      fdds::SubscriberQos qos = fdds::SUBSCRIBER_QOS_DEFAULT;
      if (!partition.empty()) qos.partition().push_back(partition.c_str());
      subscriber = participant_->create_subscriber(qos);
      if (subscriber == nullptr) Fail("cannot create a subscriber for partition '" + partition + "'");
    }
    return subscriber;
  }
  std::uint32_t domain_id() const { return domain_id_; }
  const std::string& profile() const { return profile_; }
  bool secure() const { return secure_; }
  // Why an endpoint could not be created, for the error message.
  std::string EndpointHint() const {
    return secure_ ? " (inconsistent QoS, or DDS Security: this identity's permissions do not grant it; Fast "
                     "DDS's log above says which)"
                   : " (inconsistent QoS?)";
  }

 private:
  void Destroy() {
    if (participant_ == nullptr) return;
    // Deletes the publishers, subscribers and topics (and any endpoint left behind).
    participant_->delete_contained_entities();
    fdds::DomainParticipantFactory::get_instance()->delete_participant(participant_);
    participant_ = nullptr;
  }

  std::uint32_t domain_id_;
  std::string profile_;
  bool secure_ = false;
  fdds::DomainParticipant* participant_ = nullptr;
  std::mutex mutex_;
  std::map<std::string, fdds::Topic*> topics_;
  std::map<std::string, fdds::Publisher*> publishers_;    // by partition
  std::map<std::string, fdds::Subscriber*> subscribers_;  // by partition
};

// Listener state shared by the writer and reader listeners. Callbacks run on Fast DDS
// threads; they only take `mutex`, never a Fast DDS lock, so waiting here cannot deadlock
// with them.
struct ListenerState {
  mutable std::mutex mutex;
  mutable std::condition_variable cv;
  EndpointCounters counters;
  bool data_signal = false;  // reader: set by on_data_available, cleared by the waiter

  // A reader of a per-head family has one DataReader per head and one listener: each keeps
  // its own counters (Fast DDS reports totals per DataReader) and `counters` is their sum.
  std::map<const void*, EndpointCounters> per_endpoint;

  template <typename Apply>
  void Update(Apply apply) {
    {
      std::lock_guard<std::mutex> lock(mutex);
      apply(counters);
    }
    cv.notify_all();
  }
  template <typename Apply>
  void UpdateFor(const void* endpoint, Apply apply) {
    {
      std::lock_guard<std::mutex> lock(mutex);
      apply(per_endpoint[endpoint]);
      EndpointCounters sum;
      for (const auto& [key, c] : per_endpoint) {
        sum.matched += c.matched;
        sum.deadline_missed += c.deadline_missed;
        sum.incompatible_qos += c.incompatible_qos;
        sum.samples_lost += c.samples_lost;
        sum.alive_writers += c.alive_writers;
        sum.liveliness_lost += c.liveliness_lost;
      }
      counters = sum;
    }
    cv.notify_all();
  }
  EndpointCounters Snapshot() const {
    std::lock_guard<std::mutex> lock(mutex);
    return counters;
  }
  bool WaitForMatched(std::chrono::milliseconds timeout, int count) const {
    return WaitUntil(mutex, cv, timeout, [&] { return counters.matched >= count; });
  }
};

class WriterCore::Listener : public fdds::DataWriterListener {
 public:
  void on_publication_matched(fdds::DataWriter*,
                              const fdds::PublicationMatchedStatus& info) override {
    state.Update([&](EndpointCounters& c) { c.matched = info.current_count; });
  }
  void on_offered_deadline_missed(fdds::DataWriter*,
                                  const fdds::OfferedDeadlineMissedStatus& status) override {
    state.Update([&](EndpointCounters& c) { c.deadline_missed = status.total_count; });
  }
  void on_offered_incompatible_qos(fdds::DataWriter*,
                                   const fdds::OfferedIncompatibleQosStatus& status) override {
    state.Update([&](EndpointCounters& c) { c.incompatible_qos = status.total_count; });
  }

  ListenerState state;
};

WriterCore::WriterCore(std::shared_ptr<ParticipantCore> participant,
                       const std::string& topic_name, fdds::TypeSupport type,
                       const std::string& profile, const std::string& partition)
    : participant_(std::move(participant)),
      topic_name_(topic_name),
      partition_(partition),
      listener_(std::make_unique<Listener>()) {
  fdds::Topic* topic = participant_->EnsureTopic(topic_name, std::move(type));
  fdds::Publisher* publisher = participant_->PublisherFor(partition_);
  fdds::DataWriterQos qos;
  if (!Ok(publisher->get_datawriter_qos_from_profile(profile, qos))) {
    Fail("data_writer profile '" + profile + "' for topic '" + topic_name +
         "' not found in the loaded QoS profiles");
  }
  writer_ = publisher->create_datawriter_with_profile(topic, profile, listener_.get(),
                                                      fdds::StatusMask::all());
  if (writer_ == nullptr) {
    Fail("cannot create writer on topic '" + topic_name + "' with profile '" + profile + "'" +
         participant_->EndpointHint());
  }
}

WriterCore::~WriterCore() {
  if (writer_ != nullptr) participant_->PublisherFor(partition_)->delete_datawriter(writer_);
}

bool WriterCore::Write(const void* sample) {
  // Fast DDS takes a non-const pointer but only serializes the sample.
  return Ok(writer_->write(const_cast<void*>(sample), fdds::HANDLE_NIL));
}

bool WriterCore::Dispose(const void* sample) {
  return Ok(writer_->dispose(const_cast<void*>(sample), fdds::HANDLE_NIL));
}

bool WriterCore::WaitForMatched(std::chrono::milliseconds timeout, int count) const {
  return listener_->state.WaitForMatched(timeout, count);
}

bool WriterCore::WaitForAcknowledgments(std::chrono::milliseconds timeout) const {
  const auto ms = timeout.count();
  const eprosima::fastrtps::Duration_t duration(static_cast<std::int32_t>(ms / 1000),
                                                static_cast<std::uint32_t>((ms % 1000) * 1000000));
  return writer_->wait_for_acknowledgments(duration) == eprosima::fastrtps::types::ReturnCode_t::RETCODE_OK;
}

bool WriterCore::Durable() const { return writer_->get_qos().durability().kind != fdds::VOLATILE_DURABILITY_QOS; }

EndpointCounters WriterCore::counters() const { return listener_->state.Snapshot(); }

class ReaderCore::Listener : public fdds::DataReaderListener {
 public:
  void on_data_available(fdds::DataReader*) override {
    {
      std::lock_guard<std::mutex> lock(state.mutex);
      state.data_signal = true;
    }
    state.cv.notify_all();
  }
  void on_subscription_matched(fdds::DataReader* reader,
                               const fdds::SubscriptionMatchedStatus& info) override {
    state.UpdateFor(reader, [&](EndpointCounters& c) { c.matched = info.current_count; });
  }
  void on_requested_deadline_missed(
      fdds::DataReader* reader, const eprosima::fastrtps::RequestedDeadlineMissedStatus& status) override {
    state.UpdateFor(reader, [&](EndpointCounters& c) { c.deadline_missed = status.total_count; });
  }
  void on_requested_incompatible_qos(
      fdds::DataReader* reader, const fdds::RequestedIncompatibleQosStatus& status) override {
    state.UpdateFor(reader, [&](EndpointCounters& c) { c.incompatible_qos = status.total_count; });
  }
  void on_liveliness_changed(fdds::DataReader* reader, const fdds::LivelinessChangedStatus& status) override {
    state.UpdateFor(reader, [&](EndpointCounters& c) {
      c.alive_writers = status.alive_count;
      if (status.not_alive_count_change > 0) c.liveliness_lost += static_cast<std::uint64_t>(status.not_alive_count_change);
    });
  }
  void on_sample_lost(fdds::DataReader* reader, const fdds::SampleLostStatus& status) override {
    state.UpdateFor(reader, [&](EndpointCounters& c) { c.samples_lost = static_cast<std::uint64_t>(status.total_count); });
  }

  ListenerState state;
};

ReaderCore::ReaderCore(std::shared_ptr<ParticipantCore> participant,
                       const std::string& topic_name, fdds::TypeSupport type,
                       const std::string& profile, const std::string& partition,
                       const std::vector<std::string>& heads)
    : participant_(std::move(participant)),
      topic_name_(topic_name),
      partition_(partition),
      listener_(std::make_unique<Listener>()) {
  fdds::Subscriber* subscriber = participant_->SubscriberFor(partition_);
  fdds::DataReaderQos qos;
  if (!Ok(subscriber->get_datareader_qos_from_profile(profile, qos))) {
    Fail("data_reader profile '" + profile + "' for topic '" + topic_name +
         "' not found in the loaded QoS profiles");
  }
  std::vector<std::string> wire_names;
  if (heads.empty()) wire_names.push_back(topic_name);
  for (const std::string& head : heads) wire_names.push_back(HeadTopicName(topic_name, head));
  for (const std::string& wire_name : wire_names) {
    fdds::Topic* topic = participant_->EnsureTopic(wire_name, type);
    fdds::DataReader* reader =
        subscriber->create_datareader_with_profile(topic, profile, listener_.get(), fdds::StatusMask::all());
    if (reader == nullptr) {
      Fail("cannot create reader on topic '" + wire_name + "' with profile '" + profile + "'" +
           participant_->EndpointHint());
    }
    readers_.push_back(reader);
  }
}

ReaderCore::~ReaderCore() {
  for (fdds::DataReader* reader : readers_) participant_->SubscriberFor(partition_)->delete_datareader(reader);
}

bool ReaderCore::TakeNext(void* sample, SampleMeta* meta) {
  // Round robin over the heads' readers, so a busy head cannot starve another.
  for (std::size_t tried = 0; tried < readers_.size(); ++tried) {
    fdds::DataReader* reader = readers_[next_ % readers_.size()];
    fdds::SampleInfo info;
    while (Ok(reader->take_next_sample(sample, &info))) {
      if (!info.valid_data) continue;
      if (meta != nullptr) {
        meta->source_unix_ns = info.source_timestamp.to_ns();
        meta->writer_participant = GuidPrefixHex(info.sample_identity.writer_guid().guidPrefix.value);
      }
      next_ = (next_ + 1) % readers_.size();
      return true;
    }
    next_ = (next_ + 1) % readers_.size();
  }
  return false;
}

std::uint64_t ReaderCore::UnreadCount() const {
  std::uint64_t unread = 0;
  for (fdds::DataReader* reader : readers_) unread += reader->get_unread_count();
  return unread;
}

bool ReaderCore::WaitForData(std::chrono::milliseconds timeout) const {
  // The unread count is read without holding the listener mutex (it takes a Fast DDS lock
  // that callbacks may hold while they take ours). The signal is cleared before the count
  // is read, so a sample arriving in between sets it again and is not missed. The wait is
  // also cut into slices so that a coalesced notification costs at most one slice.
  constexpr std::chrono::milliseconds kSlice{50};
  const auto deadline = std::chrono::steady_clock::now() + timeout;
  ListenerState& state = listener_->state;
  for (;;) {
    {
      std::lock_guard<std::mutex> lock(state.mutex);
      state.data_signal = false;
    }
    if (UnreadCount() > 0) return true;
    const auto now = std::chrono::steady_clock::now();
    if (now >= deadline) return false;
    const auto slice = std::min<std::chrono::steady_clock::duration>(deadline - now, kSlice);
    std::unique_lock<std::mutex> lock(state.mutex);
    state.cv.wait_for(lock, slice, [&] { return state.data_signal; });
  }
}

bool ReaderCore::WaitForMatched(std::chrono::milliseconds timeout, int count) const {
  return listener_->state.WaitForMatched(timeout, count);
}

EndpointCounters ReaderCore::counters() const { return listener_->state.Snapshot(); }

std::optional<double> ReaderCore::DeadlinePeriodSeconds() const {
  const eprosima::fastrtps::Duration_t period = readers_.front()->get_qos().deadline().period;
  if (period == eprosima::fastrtps::c_TimeInfinite) return std::nullopt;
  return static_cast<double>(period.seconds) + 1e-9 * static_cast<double>(period.nanosec);
}

}  // namespace detail

Participant::Participant(const ParticipantOptions& options)
    : core_(std::make_shared<detail::ParticipantCore>(options)) {}

std::uint32_t Participant::domain_id() const { return core_->domain_id(); }
const std::string& Participant::profile() const { return core_->profile(); }
fdds::DomainParticipant* Participant::native() const { return core_->participant(); }
bool Participant::secure() const { return core_->secure(); }
std::string Participant::guid_prefix() const {
  return detail::GuidPrefixHex(core_->participant()->guid().guidPrefix.value);
}

}  // namespace astrodeck::dds
