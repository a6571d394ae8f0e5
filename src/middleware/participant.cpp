#include "coop/middleware/participant.hpp"

#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fastdds/dds/domain/DomainParticipantFactory.hpp>
#include <fastdds/dds/log/Log.hpp>
#include <mutex>
#include <thread>

#include "coop/middleware/security.hpp"
#include "coop/middleware/transports.hpp"
#include "coop/msg/type_objects.h"

namespace coop::dds {

namespace {

std::string kindOf(const std::string& topic_name) {
  const std::size_t slash = topic_name.rfind('/');
  return slash == std::string::npos ? topic_name : topic_name.substr(slash + 1);
}

bool hasSharedMemory(const fdds::DomainParticipantQos& qos) {
  const auto& transports = qos.transport().user_transports;
  return !qos.transport().use_builtin_transports &&
         std::any_of(transports.begin(), transports.end(), [](const auto& t) {
           return std::dynamic_pointer_cast<compat::SharedMemDescriptor>(t) != nullptr;
         });
}

// COOP_FASTDDS_LOG=warning (or info) lets Fast DDS print more than its errors: its warnings
// name what its transports do behind the project's back (a shared-memory port found unhealthy
// and made anew, a locator that could not be opened), which the project's own messages cannot
// see. Read once per process, before its first participant.
void applyFastDdsLogLevel() {
  static std::once_flag once;
  std::call_once(once, [] {
    const char* level = std::getenv("COOP_FASTDDS_LOG");
    if (level == nullptr || *level == '\0' || std::strcmp(level, "error") == 0) {
      return;
    }
    using Log = fdds::Log;
    if (std::strcmp(level, "warning") == 0) {
      Log::SetVerbosity(Log::Kind::Warning);
    } else if (std::strcmp(level, "info") == 0) {
      Log::SetVerbosity(Log::Kind::Info);
    } else {
      std::fprintf(stderr,
                   "coop: warning: COOP_FASTDDS_LOG='%s' is not error, warning or info; Fast DDS "
                   "keeps printing its errors only\n",
                   level);
    }
  });
}

// Every participant of the project is made here, with its transports as the version needs them
// (compat::prepareTransports).
fdds::DomainParticipant* createParticipant(int domain_id, fdds::DomainParticipantQos qos,
                                           fdds::DomainParticipantListener* listener) {
  applyFastDdsLogLevel();
  compat::prepareTransports(qos);
  return fdds::DomainParticipantFactory::get_instance()->create_participant(
      static_cast<fdds::DomainId_t>(domain_id), qos, listener, fdds::StatusMask::none());
}

// The profile's participant QoS, serving type lookups, with the identity's security files
// (secure sets) and the override's transport (and its discovery locators) if there is one.
fdds::DomainParticipant* participantFromProfile(int domain_id, const ProfileSelection& p,
                                                fdds::DomainParticipantListener* listener) {
  auto* factory = fdds::DomainParticipantFactory::get_instance();
  // As create_participant_with_profile does: the default XML file may set the base QoS.
  factory->load_profiles();
  fdds::DomainParticipantQos qos;
  if (!compat::ok(factory->get_participant_qos_from_profile(p.name, qos))) {
    return nullptr;
  }
  // The server answers tools that ask for the TypeObjects of our types (docs/dynamic_types.md).
  compat::serveTypeLookup(qos);
  if (p.participant_id >= 0) {
    qos.wire_protocol().participant_id = p.participant_id;
  }
  if (p.run_node) {
    qos.name(runNodeName(p.identity));
  }
  if (declaresSecurity(qos)) {
    addSecurityFiles(p, qos);  // the files of this participant's identity
  }
  if (p.overrides.transport.empty()) {
    return createParticipant(domain_id, qos, listener);
  }
  Transport transport{};
  transportFromName(p.overrides.transport, transport);
  setIntraprocessDelivery(transport);
  // A shared-memory set keeps its own descriptor (its segment and queue sizes) for the three
  // transports that run over shared memory; only the delivery path changes.
  if (transport != Transport::kUdpLoopback && hasSharedMemory(qos)) {
    return createParticipant(domain_id, qos, listener);
  }
  const fdds::DomainParticipantQos t =
      transportParticipantQos(transport, p.overrides.drop_data_percent, domain_id);
  qos.transport() = t.transport();
  qos.wire_protocol().builtin.initialPeersList = t.wire_protocol().builtin.initialPeersList;
  qos.wire_protocol().builtin.metatrafficUnicastLocatorList =
      t.wire_protocol().builtin.metatrafficUnicastLocatorList;
  qos.wire_protocol().default_unicast_locator_list = t.wire_protocol().default_unicast_locator_list;
  return createParticipant(domain_id, qos, listener);
}

template <typename Qos>
void applyOverride(const QosOverride& o, Qos& qos) {
  if (!o.reliability.empty()) {
    Reliability r = Reliability::kBestEffort;
    reliabilityFromName(o.reliability, r);  // checkQosOverride has refused any other word
    qos.reliability().kind = r == Reliability::kReliable ? fdds::RELIABLE_RELIABILITY_QOS
                                                         : fdds::BEST_EFFORT_RELIABILITY_QOS;
  }
  if (o.history_depth > 0) {
    qos.history().kind = fdds::KEEP_LAST_HISTORY_QOS;
    qos.history().depth = o.history_depth;
    // The default limits (400 per instance) would refuse a deeper history.
    auto& limits = qos.resource_limits();
    // A limit of 0 or less is unlimited and stays so.
    auto raise = [&o](int32_t& limit) {
      limit = limit > 0 ? std::max(limit, o.history_depth) : limit;
    };
    raise(limits.max_samples_per_instance);
    raise(limits.max_samples);
  }
  if (o.deadline_s > 0.0 && qos.deadline().period != compat::kInfinite) {
    qos.deadline().period = compat::Duration(o.deadline_s);
  }
  if (o.without_liveliness) {
    qos.liveliness().lease_duration = compat::kInfinite;
    qos.liveliness().announcement_period = compat::kInfinite;
  }
  if (!o.transport.empty()) {
    if (o.transport == transportName(Transport::kDataSharing)) {
      qos.data_sharing().automatic();
    } else {
      qos.data_sharing().off();
    }
  }
}

// A lease only where it finds a dead writer (compat::kLeaseFindsDeadWriters), and never for
// participants that share one process (without_liveliness); the profile's own liveliness stays
// otherwise. Readers request the same lease: Fast DDS watches a matched writer's lease only
// for a reader whose own lease is finite, and a writer offering none (infinite) does not match
// such a reader.
bool leaseApplies(const QosOverride& o) noexcept {
  return compat::kLeaseFindsDeadWriters && o.liveliness_lease_s > 0.0 && !o.without_liveliness;
}

template <typename Qos>
void applyLease(const QosOverride& o, Qos& qos) {
  if (leaseApplies(o)) {
    qos.liveliness().kind = fdds::AUTOMATIC_LIVELINESS_QOS;
    qos.liveliness().lease_duration = compat::Duration(o.liveliness_lease_s);
    qos.liveliness().announcement_period = compat::Duration(o.liveliness_assert_period_s);
  }
}

// Fast DDS 2.9.1 can deadlock a reliable volatile writer: unmatching a reader drops the samples
// every remaining reader acknowledged while the writer holds its resend selector, against the
// resend thread that holds the flow controller and waits for that selector
// (compat::kVolatileReliableWriterMayDeadlock). A transient-local writer keeps acknowledged
// samples, so the drop never happens; its readers stay volatile and a late one is sent a gap,
// not the history (docs/runtime.md). Fast DDS 3 has the fix: there a writer keeps its QoS.
void keepAcknowledgedSamples(fdds::DataWriterQos& qos, const std::string& declared_in) {
  if (!compat::kVolatileReliableWriterMayDeadlock ||
      qos.reliability().kind != fdds::RELIABLE_RELIABILITY_QOS ||
      qos.durability().kind != fdds::VOLATILE_DURABILITY_QOS) {
    return;
  }
  qos.durability().kind = fdds::TRANSIENT_LOCAL_DURABILITY_QOS;
  if (!declared_in.empty()) {
    static std::once_flag once;
    std::call_once(once, [&declared_in] {
      std::fprintf(stderr,
                   "coop: note: %s declares a reliable volatile writer; it runs transient local "
                   "(a Fast DDS 2.9.1 deadlock, see docs/runtime.md)\n",
                   declared_in.c_str());
    });
  }
}

}  // namespace

// Our TypeObjects go into Fast DDS's process-wide TypeObjectFactory once, before the first
// participant of the process exists: the discovery threads of a running participant read that
// factory, and registering beside them crashed (a segfault inside the registration in 3 of 43
// runs with every node a thread of one process, beside stress-ng: docs/runtime.md, Design
// notes). Later calls wait for the first to finish (it runs once). Both constructors call it.

namespace {

// The participants of this process, by their discovery listeners: a participant deleted waits
// until every other has processed its removal (compat::kLocalReaderOutlivedByItsProxies). The
// lock is held over each deletion and its wait, so no two deletions overlap, and a listener is
// read only while its participant is listed.
struct LiveParticipants {
  std::mutex lock;
  std::vector<const RemoteEndpoints*> listeners;
};

LiveParticipants& liveParticipants() {
  static LiveParticipants live;
  return live;
}

void listLive(const RemoteEndpoints* listener) {
  LiveParticipants& live = liveParticipants();
  std::lock_guard<std::mutex> guard(live.lock);
  live.listeners.push_back(listener);
}

// Called with the lock held. A removal is one discovery message on a local transport, a few
// milliseconds; a lost one leaves the peer to its lease, which this wait does not cover.
void awaitRemovalEverywhere(const LiveParticipants& live, const compat::GuidPrefix& removed) {
  constexpr auto kLongestWait = std::chrono::seconds(2);
  const auto give_up = std::chrono::steady_clock::now() + kLongestWait;
  const auto someone_knows = [&] {
    return std::any_of(live.listeners.begin(), live.listeners.end(),
                       [&](const RemoteEndpoints* r) { return r->knows(removed); });
  };
  while (someone_knows() && std::chrono::steady_clock::now() < give_up) {
    std::this_thread::sleep_for(std::chrono::milliseconds(1));
  }
}

}  // namespace

Participant::Participant(int domain_id, const ProfileSelection& profiles)
    : profile_name_(profiles.name), profile_file_(profiles.file), overrides_(profiles.overrides) {
  checkQosOverride(overrides_);
  msg::registerTypeObjects();
  identity_ = profileSetDeclaresSecurity(profiles) ? profiles.identity : "";
  participant_ = participantFromProfile(domain_id, profiles, remote_.get());
  if (participant_ == nullptr) {
    throw ProfileError(profiles.file + ": profile '" + profiles.name +
                       "': Fast DDS could not create a participant from it" + overridesText() +
                       identityText() + " (see its log above)");
  }
  createPublisherAndSubscriber();
  listLive(remote_.get());
}

Participant::Participant(int domain_id, const fdds::DomainParticipantQos& participant_qos,
                         const fdds::DataWriterQos& writer_qos,
                         const fdds::DataReaderQos& reader_qos)
    : writer_qos_(writer_qos), reader_qos_(reader_qos) {
  msg::registerTypeObjects();
  participant_ = createParticipant(domain_id, participant_qos, remote_.get());
  if (participant_ == nullptr) {
    throw ProfileError("Fast DDS could not create a participant from the given QoS");
  }
  createPublisherAndSubscriber();
  listLive(remote_.get());
}

void Participant::createPublisherAndSubscriber() {
  publisher_ = participant_->create_publisher(fdds::PUBLISHER_QOS_DEFAULT);
  subscriber_ = participant_->create_subscriber(fdds::SUBSCRIBER_QOS_DEFAULT);
  if (publisher_ == nullptr || subscriber_ == nullptr) {
    throw ProfileError("Fast DDS could not create a publisher or subscriber");
  }
}

// Fast DDS reports the participant's own endpoints too: they are not remote.
void RemoteEndpoints::onEndpoint(fdds::DomainParticipant* self, const compat::GuidPrefix& remote,
                                 const std::string& topic, bool is_writer, compat::Discovery what) {
  if (remote == self->guid().guidPrefix || what == compat::Discovery::kOther) {
    return;
  }
  std::lock_guard<std::mutex> lock(mutex_);
  (is_writer ? writers_ : readers_)[topic] += what == compat::Discovery::kDiscovered ? 1 : -1;
}

void RemoteEndpoints::onParticipant(const compat::GuidPrefix& remote, const std::string& name,
                                    compat::Discovery what) {
  std::lock_guard<std::mutex> lock(mutex_);
  if (what == compat::Discovery::kDiscovered) {
    // Authentication may have made the entry already.
    Remote& entry =
        participants_.try_emplace(remote, Remote{std::chrono::steady_clock::now()}).first->second;
    entry.run_node = isRunNodeName(name);
  } else if (what == compat::Discovery::kRemoved) {
    participants_.erase(remote);
  }
}

void RemoteEndpoints::onAuthentication(const compat::GuidPrefix& remote, bool authorized) {
  std::lock_guard<std::mutex> lock(mutex_);
  // Authentication may be reported before discovery: either makes the entry. A refused
  // participant (no identity, a foreign or expired certificate) waits for nothing.
  Remote& entry =
      participants_.try_emplace(remote, Remote{std::chrono::steady_clock::now()}).first->second;
  entry.authenticated = authorized;
  entry.refused = !authorized;
}

int RemoteEndpoints::participants() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return static_cast<int>(participants_.size());
}

bool RemoteEndpoints::knows(const compat::GuidPrefix& remote) const {
  std::lock_guard<std::mutex> lock(mutex_);
  // A refused participant matched no endpoint, and its entry stays after it is gone.
  const auto it = participants_.find(remote);
  return it != participants_.end() && !it->second.refused;
}

int RemoteEndpoints::ofRunNodes(const std::vector<compat::GuidPrefix>& endpoints) const {
  std::lock_guard<std::mutex> lock(mutex_);
  return static_cast<int>(std::count_if(endpoints.begin(), endpoints.end(), [&](const auto& p) {
    const auto it = participants_.find(p);
    return it != participants_.end() && it->second.run_node;
  }));
}

int RemoteEndpoints::authenticated() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return static_cast<int>(std::count_if(participants_.begin(), participants_.end(),
                                        [](const auto& p) { return p.second.authenticated; }));
}

double RemoteEndpoints::longestUnauthenticatedS() const {
  const auto now = std::chrono::steady_clock::now();
  std::lock_guard<std::mutex> lock(mutex_);
  double longest_s = 0.0;
  for (const auto& [prefix, remote] : participants_) {
    if (!remote.authenticated && !remote.refused) {
      longest_s =
          std::max(longest_s, std::chrono::duration<double>(now - remote.discovered).count());
    }
  }
  return longest_s;
}

int RemoteEndpoints::writers(const std::string& topic) const {
  std::lock_guard<std::mutex> lock(mutex_);
  const auto it = writers_.find(topic);
  return it == writers_.end() ? 0 : it->second;
}

int RemoteEndpoints::readers(const std::string& topic) const {
  std::lock_guard<std::mutex> lock(mutex_);
  const auto it = readers_.find(topic);
  return it == readers_.end() ? 0 : it->second;
}

std::string Participant::discoveryText() const {
  return std::to_string(remote_->participants()) + " other participants discovered" +
         (identity_.empty() ? std::string()
                            : ", " + std::to_string(remote_->authenticated()) + " authenticated");
}

void Participant::closeReaders() {
  if (subscriber_ != nullptr) {
    subscriber_->delete_contained_entities();
  }
}

Participant::~Participant() {
  if (participant_ == nullptr) {
    return;
  }
  LiveParticipants& live = liveParticipants();
  std::lock_guard<std::mutex> guard(live.lock);
  live.listeners.erase(std::remove(live.listeners.begin(), live.listeners.end(), remote_.get()),
                       live.listeners.end());
  const compat::GuidPrefix self = participant_->guid().guidPrefix;
  participant_->delete_contained_entities();
  fdds::DomainParticipantFactory::get_instance()->delete_participant(participant_);
  if (compat::kLocalReaderOutlivedByItsProxies) {
    awaitRemovalEverywhere(live, self);
  }
}

fdds::Topic* Participant::topicFor(const std::string& name, fdds::TypeSupport type) {
  if (auto it = topics_.find(name); it != topics_.end()) {
    return it->second;
  }
  if (participant_->find_type(type.get_type_name()).empty()) {
    // Discovery announces a type's TypeObject (what dynamic-types tools decode samples with)
    // only if the factory holds it when the endpoint is created (docs/dynamic_types.md): the
    // constructor registered them.
    // Discovery carries at most the type information (the identifiers), never the TypeObject;
    // on Fast DDS 2.9 the information only when asked (compat::announceTypes says why). Tools
    // fetch the TypeObjects from the type lookup server.
    compat::announceTypes(type, overrides_.type_information);
    type.register_type(participant_);
  }
  fdds::Topic* topic =
      participant_->create_topic(name, type.get_type_name(), fdds::TOPIC_QOS_DEFAULT);
  check(topic != nullptr, "topic", name);
  topics_[name] = topic;
  return topic;
}

fdds::DataWriterQos Participant::writerQos(const std::string& topic_name) const {
  if (profile_name_.empty()) {
    fdds::DataWriterQos qos = writer_qos_;
    keepAcknowledgedSamples(qos, "");
    return qos;
  }
  fdds::DataWriterQos qos;
  const std::string profile = writerProfile(topic_name);
  check(compat::ok(publisher_->get_datawriter_qos_from_profile(profile, qos)), "data writer",
        topic_name);
  applyOverride(overrides_, qos);
  applyLease(overrides_, qos);
  // A profile's own reliable volatile writer is changed with a note; one made reliable by
  // --reliability is changed as part of that override.
  keepAcknowledgedSamples(qos, overrides_.reliability.empty()
                                   ? profile_file_ + ": profile '" + profile + "'"
                                   : std::string());
  return qos;
}

fdds::DataReaderQos Participant::readerQos(const std::string& topic_name) const {
  if (profile_name_.empty()) {
    return reader_qos_;
  }
  fdds::DataReaderQos qos;
  const std::string profile = readerProfile(topic_name);
  check(compat::ok(subscriber_->get_datareader_qos_from_profile(profile, qos)), "data reader",
        topic_name);
  applyOverride(overrides_, qos);
  applyLease(overrides_, qos);
  return qos;
}

nlohmann::json Participant::readerReport() const {
  nlohmann::json report = nlohmann::json::array();
  for (const auto& r : reader_statuses_) {
    report.push_back({{"topic", r->topic},
                      {"kind", kindOf(r->topic)},
                      {"one_way_us", r->one_way.summary()},
                      {"histogram", r->one_way.toJson()},
                      {"age_at_take_us", r->age_at_take.summary()},
                      {"age_histogram", r->age_at_take.toJson()},
                      {"latency_budget_us", r->latency_budget_us},
                      {"budget_violations", r->budget_violations},
                      {"samples_lost", r->samples_lost.load()},
                      {"samples_rejected", r->samples_rejected},
                      {"liveliness_lost", r->liveliness_lost.load()},
                      {"deadline_missed", r->deadline_missed.load()}});
  }
  return report;
}

std::string Participant::writerProfile(const std::string& topic_name) const {
  const std::string refined = profile_name_ + "." + kindOf(topic_name) + ".writer";
  fdds::DataWriterQos qos;
  return compat::ok(publisher_->get_datawriter_qos_from_profile(refined, qos))
             ? refined
             : profile_name_ + ".writer";
}

std::string Participant::readerProfile(const std::string& topic_name) const {
  const std::string refined = profile_name_ + "." + kindOf(topic_name) + ".reader";
  fdds::DataReaderQos qos;
  return compat::ok(subscriber_->get_datareader_qos_from_profile(refined, qos))
             ? refined
             : profile_name_ + ".reader";
}

std::string Participant::identityText() const {
  return identity_.empty() ? std::string()
                           : " with the security identity '" + identity_ +
                                 "' (do its certificate and permissions allow it?)";
}

std::string Participant::overridesText() const {
  if (!overrides_.any()) {
    return "";
  }
  std::string text = " with the QoS overrides";
  auto add = [&text](const std::string& field, const std::string& value, bool given) {
    text += given ? " " + field + "=" + value : "";
  };
  add("transport", overrides_.transport, !overrides_.transport.empty());
  add("reliability", overrides_.reliability, !overrides_.reliability.empty());
  add("history_depth", std::to_string(overrides_.history_depth), overrides_.history_depth > 0);
  add("deadline_s", std::to_string(overrides_.deadline_s), overrides_.deadline_s > 0.0);
  add("drop_data_percent", std::to_string(overrides_.drop_data_percent),
      overrides_.drop_data_percent >= 0);
  add("liveliness", "none", overrides_.without_liveliness);
  add("type_information", "on", overrides_.type_information);
  add("liveliness_lease_s", std::to_string(overrides_.liveliness_lease_s),
      leaseApplies(overrides_));
  return text;
}

bool Participant::leaseFindsDeadWriters() const noexcept {
  return leaseApplies(overrides_);
}

void Participant::check(bool ok, const char* what, const std::string& topic) const {
  if (!ok) {
    const std::string where = profile_name_.empty()
                                  ? std::string("explicit QoS")
                                  : profile_file_ + ": profile '" + profile_name_ + "'";
    throw ProfileError(where + ": Fast DDS could not create the " + what + " of topic '" + topic +
                       "'" + overridesText() + identityText() + " (see its log above)");
  }
}

}  // namespace coop::dds
