#pragma once
// The one place where Fast DDS 2.9 (Debian 12) and Fast DDS 3 (Debian 13) differ for this code
// base: header names, namespaces, return codes, the discovery callbacks, the process-wide
// library settings and the generated type support. Everything else in the project writes
// against the names declared here and has no version condition (docs/fastdds_versions.md).
//
// The version is told by the headers themselves: Fast DDS 3 installs <fastdds/config.hpp>, 2.9
// installs <fastrtps/config.h> and no FASTDDS_VERSION_MAJOR.

#if __has_include(<fastdds/config.hpp>)
#include <fastdds/config.hpp>
#define COOP_FASTDDS_MAJOR FASTDDS_VERSION_MAJOR
#define COOP_FASTDDS_MINOR FASTDDS_VERSION_MINOR
#define COOP_FASTDDS_PATCH FASTDDS_VERSION_MICRO
#include <fastdds/LibrarySettings.hpp>
#include <fastdds/dds/core/ReturnCode.hpp>
#include <fastdds/dds/core/Time_t.hpp>
#include <fastdds/rtps/attributes/PropertyPolicy.hpp>
#include <fastdds/rtps/common/CDRMessage_t.hpp>
#include <fastdds/rtps/common/GuidPrefix_t.hpp>
#include <fastdds/rtps/common/Locator.hpp>
#include <fastdds/rtps/common/SerializedPayload.hpp>
#include <fastdds/rtps/transport/ChainingTransport.hpp>
#include <fastdds/rtps/transport/ChainingTransportDescriptor.hpp>
#include <fastdds/rtps/transport/UDPv4TransportDescriptor.hpp>
#include <fastdds/rtps/transport/shared_mem/SharedMemTransportDescriptor.hpp>
#include <fastdds/rtps/transport/test_UDPv4TransportDescriptor.hpp>
#include <fastdds/utils/IPLocator.hpp>
#else
#include <fastrtps/config.h>
#define COOP_FASTDDS_MAJOR FASTRTPS_VERSION_MAJOR
#define COOP_FASTDDS_MINOR FASTRTPS_VERSION_MINOR
#define COOP_FASTDDS_PATCH FASTRTPS_VERSION_MICRO
#include <fastdds/rtps/attributes/PropertyPolicy.h>
#include <fastdds/rtps/common/CDRMessage_t.h>
#include <fastdds/rtps/common/Locator.h>
#include <fastdds/rtps/common/SerializedPayload.h>
#include <fastdds/rtps/common/Time_t.h>
#include <fastdds/rtps/transport/UDPv4TransportDescriptor.h>
#include <fastdds/rtps/transport/shared_mem/SharedMemTransportDescriptor.h>
#include <fastdds/rtps/transport/test_UDPv4TransportDescriptor.h>
#include <fastrtps/attributes/LibrarySettingsAttributes.h>
#include <fastrtps/types/TypesBase.h>
#include <fastrtps/utils/IPLocator.h>
#include <fastrtps/xmlparser/XMLProfileManager.h>

#include <fastdds/rtps/common/GuidPrefix_t.hpp>
#endif

#include <fastcdr/exceptions/Exception.h>

#include <chrono>
#include <cstdint>
#include <cstdio>
#include <fastdds/dds/common/InstanceHandle.hpp>
#include <fastdds/dds/domain/DomainParticipant.hpp>
#include <fastdds/dds/domain/DomainParticipantFactory.hpp>
#include <fastdds/dds/domain/DomainParticipantListener.hpp>
#include <fastdds/dds/domain/qos/DomainParticipantQos.hpp>
#include <fastdds/dds/subscriber/DataReader.hpp>
#include <fastdds/dds/topic/TypeSupport.hpp>
#include <memory>
#include <regex>
#include <string>
#include <vector>

#if COOP_FASTDDS_MAJOR != 2 && COOP_FASTDDS_MAJOR != 3
#error "coop-dds builds against Fast DDS 2.9 (Debian 12) or Fast DDS 3 (Debian 13)"
#endif

namespace coop::dds::compat {

namespace dds = eprosima::fastdds::dds;

/// "3.1.2": the Fast DDS the program was built against, for --version and summary.json.
inline std::string versionText() {
  return std::to_string(COOP_FASTDDS_MAJOR) + "." + std::to_string(COOP_FASTDDS_MINOR) + "." +
         std::to_string(COOP_FASTDDS_PATCH);
}

#if COOP_FASTDDS_MAJOR >= 3
namespace rtps = eprosima::fastdds::rtps;
using ReturnCode = dds::ReturnCode_t;  // an int32_t: 0 is OK, so never test it as a bool
inline constexpr ReturnCode kOk = dds::RETCODE_OK;
inline constexpr ReturnCode kTimeout = dds::RETCODE_TIMEOUT;
inline constexpr ReturnCode kNoData = dds::RETCODE_NO_DATA;
using Duration = dds::Duration_t;
using Time = dds::Time_t;
inline const Duration kInfinite = dds::c_TimeInfinite;
#else
namespace rtps = eprosima::fastrtps::rtps;
using ReturnCode = eprosima::fastrtps::types::ReturnCode_t;
inline const ReturnCode kOk = ReturnCode::RETCODE_OK;
inline const ReturnCode kTimeout = ReturnCode::RETCODE_TIMEOUT;
inline const ReturnCode kNoData = ReturnCode::RETCODE_NO_DATA;
using Duration = eprosima::fastrtps::Duration_t;
using Time = eprosima::fastrtps::Time_t;
inline const Duration kInfinite = eprosima::fastrtps::c_TimeInfinite;
#endif

inline bool ok(const ReturnCode& rc) noexcept {
  return rc == kOk;
}
/// Fast DDS 2.9's DataWriter::write returns a bool (true: written), 3's a ReturnCode: both go
/// through ok(). Without this overload 2.9's true would become a ReturnCode of 1, an error.
inline bool ok(bool done) noexcept {
  return done;
}

using SerializedPayload = rtps::SerializedPayload_t;
using GuidPrefix = rtps::GuidPrefix_t;
/// The participant part of an endpoint's instance handle (its GUID's first 12 bytes), as a
/// matched status's last_subscription_handle or last_publication_handle carries it.
inline GuidPrefix participantOf(const dds::InstanceHandle_t& endpoint) noexcept {
  GuidPrefix prefix;
  for (std::size_t b = 0; b < GuidPrefix::size; ++b) {
    prefix.value[b] = endpoint.value[b];
  }
  return prefix;
}
using CDRMessage = rtps::CDRMessage_t;
using Locator = rtps::Locator_t;
using IPLocator = rtps::IPLocator;
using Property = rtps::Property;
using PropertyPolicy = rtps::PropertyPolicy;
// The transport descriptors were already in eprosima::fastdds::rtps in 2.9.
using UdpV4Descriptor = eprosima::fastdds::rtps::UDPv4TransportDescriptor;
using TestUdpV4Descriptor = eprosima::fastdds::rtps::test_UDPv4TransportDescriptor;
using SharedMemDescriptor = eprosima::fastdds::rtps::SharedMemTransportDescriptor;

/// Whether a reader's loaned take hands out the sample in the payload itself (a plain type)
/// rather than one Fast DDS deserialized into its loan pool: only then may
/// DataReader::is_sample_valid read the payload's header in front of the sample. Fast DDS 3
/// asks a reader without a data representation of its own for a type plain in both XCDR
/// versions; fastddsgen 4 finds none of the project's states plain in XCDR2 (4-byte aligned
/// doubles after a 4-byte count).
inline bool takesInPlace(dds::DataReader& reader) {
#if COOP_FASTDDS_MAJOR >= 3
  const dds::TypeSupport type = reader.type();
  return type->is_plain(dds::DataRepresentationId_t::XCDR_DATA_REPRESENTATION) &&
         type->is_plain(dds::DataRepresentationId_t::XCDR2_DATA_REPRESENTATION);
#else
  return reader.type()->is_plain();
#endif
}

/// Whether an AUTOMATIC liveliness lease finds a dead writer while other participants live.
/// Fast DDS 2.9.1 asserts every AUTOMATIC writer it knows on any participant's liveliness
/// message, so a killed writer stays alive to its readers (fixed upstream by PR 4501, in every
/// 3.x); docs/faults.md, Nodes lost.
inline constexpr bool kLeaseFindsDeadWriters = COOP_FASTDDS_MAJOR >= 3;

/// Whether unmatching a reader can deadlock a reliable volatile writer: Fast DDS 2.9.1 drops
/// the acknowledged samples while it holds the writer's resend selector, against the resend
/// thread (docs/runtime.md, Design notes). Fixed upstream by PR 5432, in 3.1.2 by its backport
/// (PR 5494); never in 2.9.
inline constexpr bool kVolatileReliableWriterMayDeadlock = COOP_FASTDDS_MAJOR < 3;

/// Whether a participant's writers may keep, after another participant of this process is
/// deleted, a pointer to that participant's discovery readers for intraprocess delivery. Fast
/// DDS 2.9.1 drops them only once it processes the removal, and a writer that sends meanwhile
/// (its participant deletes an endpoint) follows the freed pointer: a segfault in
/// StatefulWriter::intraprocess_gap. Fixed upstream by PR 5034 (reference-counted local
/// readers), in every 3.x; Participant's destructor waits for the removal where it is not.
inline constexpr bool kLocalReaderOutlivedByItsProxies = COOP_FASTDDS_MAJOR < 3;

/// The prefix of every shared-memory segment, port and data-sharing file the version makes in
/// /dev/shm ("fastrtps_" in 2.9, "fastdds_" in 3): 2.9 and 3 cannot talk over shared memory.
inline constexpr const char* kShmSegmentPrefix = COOP_FASTDDS_MAJOR >= 3 ? "fastdds_" : "fastrtps_";

/// The environment variable naming the XML file Fast DDS loads by itself.
inline constexpr const char* kDefaultProfilesVariable =
    COOP_FASTDDS_MAJOR >= 3 ? "FASTDDS_DEFAULT_PROFILES_FILE" : "FASTRTPS_DEFAULT_PROFILES_FILE";

#if COOP_FASTDDS_MAJOR >= 3
/// Fast DDS 3 sends a message as a list of buffers, the last one its statistics submessage
/// (60 bytes) when the library is built with statistics, as Debian builds it. Its
/// shared-memory transport leaves that buffer out but, in 3.0 to 3.1.2 and in 3.2.0 (fixed
/// upstream by PR 5742, in 3.1.3 and 3.2.1), sizes the message before it does: each message
/// then ends in 60 bytes of whatever that part of the segment held before. Receivers parse them
/// as the sender's submessages: usually an invalid length, which ends the message before the
/// sender's liveliness is asserted; sometimes a piece of an older message, acted upon again
/// (docs/fastdds_versions.md, Shared memory on 3.1.2). This adapter hands the transport each
/// message without the statistics buffer, so it is sized right on every 3.x. Nothing is lost:
/// receivers skip the statistics of a shared-memory message.
class SharedMemWithoutStatistics final : public rtps::ChainingTransport {
 public:
  using rtps::ChainingTransport::ChainingTransport;

  bool send(rtps::SenderResource* low_sender, const std::vector<rtps::NetworkBuffer>& buffers,
            uint32_t total_bytes, rtps::LocatorsIterator* begin, rtps::LocatorsIterator* end,
            const std::chrono::steady_clock::time_point& timeout) override {
    constexpr uint32_t kStatisticsBytes = 60;      // header 4 + locator 24 + time 8 + counts 24
    constexpr unsigned char kStatisticsId = 0x80;  // FASTDDS_STATISTICS_NETWORK_SUBMESSAGE
    const bool ends_in_statistics =
        buffers.size() > 1 && buffers.back().size == kStatisticsBytes &&
        static_cast<const unsigned char*>(buffers.back().buffer)[0] == kStatisticsId;
    if (!ends_in_statistics) {
      return low_sender->send(buffers, total_bytes, begin, end, timeout);
    }
    // One list per sending thread, kept: after the first messages no send allocates.
    thread_local std::vector<rtps::NetworkBuffer> without;
    without.assign(buffers.begin(), buffers.end() - 1);
    return low_sender->send(without, total_bytes - kStatisticsBytes, begin, end, timeout);
  }

  // The shared-memory transport's own settings (sizes): what Fast DDS reads from it.
  rtps::TransportDescriptorInterface* get_configuration() override {
    return low_level_transport_->get_configuration();
  }

  void receive(rtps::TransportReceiverInterface* next, const rtps::octet* data, uint32_t size,
               const rtps::Locator_t& local, const rtps::Locator_t& remote) override {
    next->OnDataReceived(data, size, local, remote);
  }
};

struct SharedMemWithoutStatisticsDescriptor final : public rtps::ChainingTransportDescriptor {
  explicit SharedMemWithoutStatisticsDescriptor(
      std::shared_ptr<rtps::TransportDescriptorInterface> shared_memory)
      : rtps::ChainingTransportDescriptor(std::move(shared_memory)) {}
  rtps::TransportInterface* create_transport() const override {
    return new SharedMemWithoutStatistics(*this);
  }
};
#endif

/// The transports a participant is created with, as the project runs them: on Fast DDS 3 every
/// shared-memory transport goes through SharedMemWithoutStatistics. Call it last, just before
/// creating the participant (the descriptor is no longer a SharedMemTransportDescriptor after).
inline void prepareTransports([[maybe_unused]] dds::DomainParticipantQos& qos) {
#if COOP_FASTDDS_MAJOR >= 3
  for (auto& transport : qos.transport().user_transports) {
    if (std::dynamic_pointer_cast<rtps::SharedMemTransportDescriptor>(transport) != nullptr) {
      transport = std::make_shared<SharedMemWithoutStatisticsDescriptor>(transport);
    }
  }
#endif
}

/// Whether samples between participants of one process take Fast DDS's intraprocess path (on)
/// or the configured transport (off). Process-wide. Fast DDS 3 refuses a change while any
/// participant exists: then false, unless the setting already is the one asked for.
inline bool setIntraprocessDelivery(bool on) {
#if COOP_FASTDDS_MAJOR >= 3
  auto* factory = dds::DomainParticipantFactory::get_instance();
  eprosima::fastdds::LibrarySettings library;
  factory->get_library_settings(library);
  const auto wanted =
      on ? eprosima::fastdds::INTRAPROCESS_FULL : eprosima::fastdds::INTRAPROCESS_OFF;
  if (library.intraprocess_delivery == wanted) {
    return true;
  }
  library.intraprocess_delivery = wanted;
  return ok(factory->set_library_settings(library));
#else
  eprosima::fastrtps::LibrarySettingsAttributes library;
  library.intraprocess_delivery =
      on ? eprosima::fastrtps::INTRAPROCESS_FULL : eprosima::fastrtps::INTRAPROCESS_OFF;
  eprosima::fastrtps::xmlparser::XMLProfileManager::library_settings(library);
  return true;
#endif
}

/// A profile file's text as this version reads it. The project's files are written for Fast
/// DDS 3; for 2.9 two things are spelt the old way: a reliable writer's <heartbeat_period> was
/// <heartbeatPeriod>, and each discovery server of a CLIENT was a <RemoteServer> with its GUID
/// prefix around its locators, where 3 takes plain locators. The n-th locator of a list gets
/// the prefix fast-discovery-server gives server id n ("44.53.<n>.5f.45.50.52.4f.53.49.4d.41").
inline std::string profileTextForThisVersion(const std::string& text) {
#if COOP_FASTDDS_MAJOR >= 3
  return text;
#else
  std::string out =
      std::regex_replace(text, std::regex("(</?)heartbeat_period\\b"), "$1heartbeatPeriod");
  const std::regex list("(<discoveryServersList>)([\\s\\S]*?)(</discoveryServersList>)");
  const std::regex locator("<locator>[\\s\\S]*?</locator>");
  std::string result;
  auto rest = out.cbegin();
  for (std::sregex_iterator it(out.cbegin(), out.cend(), list), end; it != end; ++it) {
    result.append(rest, (*it)[0].first);
    result += (*it)[1].str();
    const std::string body = (*it)[2].str();
    int id = 0;
    for (std::sregex_iterator l(body.cbegin(), body.cend(), locator); l != end; ++l, ++id) {
      char prefix[64];
      std::snprintf(prefix, sizeof prefix, "44.53.%02x.5f.45.50.52.4f.53.49.4d.41", id & 0xff);
      result += std::string("<RemoteServer prefix=\"") + prefix +
                "\"><metatrafficUnicastLocatorList>" + l->str() +
                "</metatrafficUnicastLocatorList></RemoteServer>";
    }
    result += (*it)[3].str();
    rest = (*it)[0].second;
  }
  result.append(rest, out.cend());
  return result;
#endif
}

/// Forgets every XML profile loaded so far (the fuzzer, between inputs). Fast DDS 3 has no
/// public way to: there the profiles of earlier files stay loaded.
inline void forgetLoadedProfiles() {
#if COOP_FASTDDS_MAJOR < 3
  eprosima::fastrtps::xmlparser::XMLProfileManager::DeleteInstance();
#endif
}

/// Fast DDS 2.9 answers type-lookup requests (what tools without our generated code ask for a
/// type's TypeObject with) only when told to; Fast DDS 3 always does.
inline void serveTypeLookup([[maybe_unused]] dds::DomainParticipantQos& qos) noexcept {
#if COOP_FASTDDS_MAJOR < 3
  qos.wire_protocol().builtin.typelookup_config.use_server = true;
#endif
}

/// What a type announces in discovery. Fast DDS 2.9 puts a type's whole TypeObject there unless
/// told not to, and a 2.9 participant without our types then builds a DynamicType of each and
/// crashes on an array of structs: never. Its TypeInformation (the identifiers), which tools
/// that read topics without generated code need, only when asked: Eclipse Cyclone DDS 0.10
/// refuses 2.9's TypeInformation ("pid 75 (TYPE_INFORMATION) invalid") and with it every
/// endpoint that carries it. Fast DDS 3 always announces the TypeInformation of XTypes 1.3 and
/// never TypeObjects.
inline void announceTypes([[maybe_unused]] dds::TypeSupport& type,
                          [[maybe_unused]] bool type_information) noexcept {
#if COOP_FASTDDS_MAJOR < 3
  type->auto_fill_type_object(false);
  type->auto_fill_type_information(type_information);
#endif
}

// --- generated type support ------------------------------------------------------------------

template <typename PubSub>
bool serialize(PubSub& type, const typename PubSub::type& sample, SerializedPayload& payload) {
#if COOP_FASTDDS_MAJOR >= 3
  return type.serialize(&sample, payload, dds::DEFAULT_DATA_REPRESENTATION);
#else
  return type.serialize(const_cast<typename PubSub::type*>(&sample), &payload);
#endif
}

template <typename PubSub>
bool deserialize(PubSub& type, SerializedPayload& payload, typename PubSub::type& sample) {
#if COOP_FASTDDS_MAJOR >= 3
  return type.deserialize(payload, &sample);
#else
  return type.deserialize(&payload, &sample);
#endif
}

/// The serialized size of this sample, encapsulation included [bytes].
template <typename PubSub>
std::uint32_t serializedSize(PubSub& type, const typename PubSub::type& sample) {
#if COOP_FASTDDS_MAJOR >= 3
  return type.calculate_serialized_size(&sample, dds::DEFAULT_DATA_REPRESENTATION);
#else
  return type.getSerializedSizeProvider(const_cast<typename PubSub::type*>(&sample))();
#endif
}

/// The largest serialized size of the type, encapsulation included [bytes].
template <typename PubSub>
std::uint32_t maxSerializedSize(const PubSub& type) {
#if COOP_FASTDDS_MAJOR >= 3
  return type.max_serialized_type_size;
#else
  return type.m_typeSize;
#endif
}

/// Whether the type is keyed (its generated code computes a key).
template <typename PubSub>
bool hasKey(const PubSub& type) {
#if COOP_FASTDDS_MAJOR >= 3
  return type.is_compute_key_provided;
#else
  return type.m_isGetKeyDefined;
#endif
}

/// The generated type support with a deserialize that refuses what Fast CDR refuses. Fast CDR
/// throws BadParamException for an encapsulation header it does not know (a first byte other
/// than 0, or a kind byte such as 0x80); fastddsgen 2.3's deserialize lets that through, and it
/// would leave a reader's take (noexcept) and end the process. fastddsgen 4's catches it: there
/// the wrapper changes nothing. A refused sample is dropped by the reader.
template <typename PubSub>
class WireType final : public PubSub {
 public:
#if COOP_FASTDDS_MAJOR >= 3
  bool deserialize(SerializedPayload& payload, void* data) override {
    try {
      return PubSub::deserialize(payload, data);
    } catch (const eprosima::fastcdr::exception::Exception&) {
      return false;
    }
  }
#else
  bool deserialize(SerializedPayload* payload, void* data) override {
    try {
      return PubSub::deserialize(payload, data);
    } catch (const eprosima::fastcdr::exception::Exception&) {
      return false;
    }
  }
#endif
};

/// A type support that lets a subclass change each payload after the generated serialize
/// (tests: a writer that sends bytes the generated code would never write).
template <typename PubSub>
class RewritingType : public PubSub {
 public:
  virtual void rewrite(const typename PubSub::type& sample, SerializedPayload& payload) = 0;
#if COOP_FASTDDS_MAJOR >= 3
  bool serialize(const void* const data, SerializedPayload& payload,
                 dds::DataRepresentationId_t representation) override {
    const bool done = PubSub::serialize(data, payload, representation);
    rewrite(*static_cast<const typename PubSub::type*>(data), payload);
    return done;
  }
#else
  bool serialize(void* data, SerializedPayload* payload) override {
    const bool done = PubSub::serialize(data, payload);
    rewrite(*static_cast<const typename PubSub::type*>(data), *payload);
    return done;
  }
#endif
};

// --- discovery --------------------------------------------------------------------------------

enum class Discovery { kDiscovered, kRemoved, kOther };

/// Fast DDS's discovery callbacks, which 3 renamed and retyped, as three neutral ones. Called
/// from Fast DDS's discovery threads.
class DiscoveryListener : public dds::DomainParticipantListener {
 public:
  /// A writer or reader of another participant (or of this one: compare `remote` with the
  /// participant's own prefix) on `topic`.
  virtual void onEndpoint(dds::DomainParticipant* self, const GuidPrefix& remote,
                          const std::string& topic, bool is_writer, Discovery what) = 0;
  /// A participant discovered, gone or changed, with the name it gives itself.
  virtual void onParticipant(const GuidPrefix& remote, const std::string& name, Discovery what) = 0;
  /// A secure participant's handshake ended: authorized, or refused.
  virtual void onAuthentication(const GuidPrefix& remote, bool authorized) = 0;

#if COOP_FASTDDS_MAJOR >= 3
  void on_data_writer_discovery(dds::DomainParticipant* self, rtps::WriterDiscoveryStatus reason,
                                const dds::PublicationBuiltinTopicData& info,
                                bool& should_be_ignored) override {
    should_be_ignored = false;
    onEndpoint(self, info.guid.guidPrefix, info.topic_name.to_string(), true,
               reason == rtps::WriterDiscoveryStatus::DISCOVERED_WRITER ? Discovery::kDiscovered
               : reason == rtps::WriterDiscoveryStatus::REMOVED_WRITER  ? Discovery::kRemoved
                                                                        : Discovery::kOther);
  }
  void on_data_reader_discovery(dds::DomainParticipant* self, rtps::ReaderDiscoveryStatus reason,
                                const dds::SubscriptionBuiltinTopicData& info,
                                bool& should_be_ignored) override {
    should_be_ignored = false;
    onEndpoint(self, info.guid.guidPrefix, info.topic_name.to_string(), false,
               reason == rtps::ReaderDiscoveryStatus::DISCOVERED_READER ? Discovery::kDiscovered
               : reason == rtps::ReaderDiscoveryStatus::REMOVED_READER  ? Discovery::kRemoved
                                                                        : Discovery::kOther);
  }
  void on_participant_discovery(dds::DomainParticipant*, rtps::ParticipantDiscoveryStatus reason,
                                const dds::ParticipantBuiltinTopicData& info,
                                bool& should_be_ignored) override {
    using Status = rtps::ParticipantDiscoveryStatus;
    should_be_ignored = false;
    onParticipant(info.guid.guidPrefix, info.participant_name.to_string(),
                  reason == Status::DISCOVERED_PARTICIPANT ? Discovery::kDiscovered
                  : reason == Status::REMOVED_PARTICIPANT || reason == Status::DROPPED_PARTICIPANT
                      ? Discovery::kRemoved
                      : Discovery::kOther);
  }
#else
  void on_publisher_discovery(dds::DomainParticipant* self,
                              rtps::WriterDiscoveryInfo&& info) override {
    using Status = rtps::WriterDiscoveryInfo::DISCOVERY_STATUS;
    onEndpoint(self, info.info.guid().guidPrefix, info.info.topicName().to_string(), true,
               info.status == Status::DISCOVERED_WRITER ? Discovery::kDiscovered
               : info.status == Status::REMOVED_WRITER  ? Discovery::kRemoved
                                                        : Discovery::kOther);
  }
  void on_subscriber_discovery(dds::DomainParticipant* self,
                               rtps::ReaderDiscoveryInfo&& info) override {
    using Status = rtps::ReaderDiscoveryInfo::DISCOVERY_STATUS;
    onEndpoint(self, info.info.guid().guidPrefix, info.info.topicName().to_string(), false,
               info.status == Status::DISCOVERED_READER ? Discovery::kDiscovered
               : info.status == Status::REMOVED_READER  ? Discovery::kRemoved
                                                        : Discovery::kOther);
  }
  void on_participant_discovery(dds::DomainParticipant*,
                                rtps::ParticipantDiscoveryInfo&& info) override {
    using Status = rtps::ParticipantDiscoveryInfo::DISCOVERY_STATUS;
    onParticipant(
        info.info.m_guid.guidPrefix, info.info.m_participantName.to_string(),
        info.status == Status::DISCOVERED_PARTICIPANT ? Discovery::kDiscovered
        : info.status == Status::REMOVED_PARTICIPANT || info.status == Status::DROPPED_PARTICIPANT
            ? Discovery::kRemoved
            : Discovery::kOther);
  }
#endif
#if HAVE_SECURITY
  void onParticipantAuthentication(dds::DomainParticipant*,
                                   rtps::ParticipantAuthenticationInfo&& info) override {
    onAuthentication(info.guid.guidPrefix,
                     info.status == rtps::ParticipantAuthenticationInfo::AUTHORIZED_PARTICIPANT);
  }
#endif
};

}  // namespace coop::dds::compat
