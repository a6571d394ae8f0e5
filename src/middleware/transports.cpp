#include "coop/middleware/transports.hpp"

#include <unistd.h>

#include <atomic>
#include <functional>
#include <memory>
#include <mutex>
#include <stdexcept>
#include <string>
#include <vector>

#include "coop/core/parameter/rule.hpp"
#include "coop/middleware/fastdds_compat.hpp"

namespace coop::dds {

const char* transportName(Transport t) noexcept {
  switch (t) {
    case Transport::kIntraprocess:
      return "intraprocess";
    case Transport::kDataSharing:
      return "data_sharing";
    case Transport::kSharedMemory:
      return "shared_memory";
    case Transport::kUdpLoopback:
      return "udp_loopback";
  }
  return "unknown";
}

namespace {

constexpr parameter::WordTable<Transport, 4> kTransports{
    {Transport::kIntraprocess, Transport::kSharedMemory, Transport::kDataSharing,
     Transport::kUdpLoopback},
    transportName};

}  // namespace

bool transportFromName(const std::string& name, Transport& t) noexcept {
  return kTransports.fromWord(name, t);
}

const std::vector<std::string>& transportNames() {
  static const std::vector<std::string> names = kTransports.words();
  return names;
}

void setIntraprocessDelivery(Transport transport) {
  // Process-wide state that the nodes of one process may set from their own threads.
  static std::mutex lock;
  std::lock_guard<std::mutex> guard(lock);
  if (!compat::setIntraprocessDelivery(transport == Transport::kIntraprocess)) {
    throw std::runtime_error(std::string("transport ") + transportName(transport) +
                             ": Fast DDS cannot switch intraprocess delivery " +
                             (transport == Transport::kIntraprocess ? "on" : "off") +
                             " while another participant of this process exists");
  }
}

namespace {

// UDPv4 (or the test UDPv4 that drops) on 127.0.0.1 only.
template <typename Descriptor>
std::shared_ptr<Descriptor> loopbackUdp() {
  auto udp = std::make_shared<Descriptor>();
  udp->interfaceWhiteList.push_back("127.0.0.1");
  // Unicast discovery probes the ports of participant ids 0 .. range - 1, and a process
  // numbers its participants on, across domains: leave room for many in one process.
  udp->maxInitialPeersRange = 32;
  return udp;
}

// True for a share `percent` / 100 of the user data submessages, independently of each other.
// Builtin writers (discovery, liveliness: entity kinds 0xC_) pass, so loss hits the
// application's topics and discovery still completes. The filter sees the submessage from
// its extra flags on: the writer's entity id is at +8, its kind in the last byte.
std::function<bool(compat::CDRMessage&)> randomDrop(int percent) {
  auto counter = std::make_shared<std::atomic<std::uint64_t>>(static_cast<std::uint64_t>(getpid()) *
                                                              0x9E3779B97F4A7C15ull);
  const double p = percent / 100.0;
  return [counter, p](compat::CDRMessage& msg) {
    const std::uint32_t kind_at = msg.pos + 11;
    if (kind_at >= msg.length || (msg.buffer[kind_at] & 0xC0) == 0xC0) {
      return false;
    }
    std::uint64_t z = counter->fetch_add(0x9E3779B97F4A7C15ull) + 0x9E3779B97F4A7C15ull;
    z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
    z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
    z ^= z >> 31;
    return static_cast<double>(z >> 11) * (1.0 / 9007199254740992.0) < p;
  };
}

}  // namespace

eprosima::fastdds::dds::DomainParticipantQos transportParticipantQos(Transport transport,
                                                                     int drop_data_percent,
                                                                     int domain_id) {
  using compat::IPLocator;
  using Locator_t = compat::Locator;
  eprosima::fastdds::dds::DomainParticipantQos qos;
  qos.transport().use_builtin_transports = false;
  if (transport != Transport::kUdpLoopback) {
    qos.transport().user_transports.push_back(std::make_shared<compat::SharedMemDescriptor>());
    return qos;
  }
  if (drop_data_percent >= 0) {
    auto lossy = loopbackUdp<compat::TestUdpV4Descriptor>();
    // The descriptor's own percentage drops every (100 / p)-th message, a fixed pattern that
    // can hit one reader every time; each data message is dropped at random instead, with
    // the asked probability (a seeded hash of a counter: lock-free across sending threads).
    lossy->dropDataMessagesPercentage = 0;
    lossy->drop_data_messages_filter_ = randomDrop(drop_data_percent);
    qos.transport().user_transports.push_back(lossy);
  } else {
    qos.transport().user_transports.push_back(loopbackUdp<compat::UdpV4Descriptor>());
  }
  Locator_t loopback;
  loopback.kind = LOCATOR_KIND_UDPv4;
  IPLocator::setIPv4(loopback, 127, 0, 0, 1);
  qos.wire_protocol().builtin.initialPeersList.push_back(loopback);
  if (drop_data_percent >= 0) {
    // The test transport probes only participant ids 0 .. 3 from a port-less peer (it ignores
    // maxInitialPeersRange): name the discovery port of every id 0 .. 31 (RTPS's well-known
    // ports: 7400 + 250 domain + 10 + 2 id).
    for (std::uint32_t id = 0; id < 32; ++id) {
      Locator_t peer = loopback;
      peer.port = 7400 + 250 * static_cast<std::uint32_t>(domain_id) + 10 + 2 * id;
      qos.wire_protocol().builtin.initialPeersList.push_back(peer);
    }
  }
  qos.wire_protocol().builtin.metatrafficUnicastLocatorList.push_back(loopback);
  qos.wire_protocol().default_unicast_locator_list.push_back(loopback);
  return qos;
}

eprosima::fastdds::dds::DomainParticipantQos configureTransport(
    Transport transport, eprosima::fastdds::dds::DataWriterQos& writer,
    eprosima::fastdds::dds::DataReaderQos& reader) {
  setIntraprocessDelivery(transport);
  if (transport == Transport::kDataSharing) {
    writer.data_sharing().automatic();
    reader.data_sharing().automatic();
  } else {
    writer.data_sharing().off();
    reader.data_sharing().off();
  }
  return transportParticipantQos(transport);
}

}  // namespace coop::dds
