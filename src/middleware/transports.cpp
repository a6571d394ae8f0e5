#include "coop/middleware/transports.hpp"

#include <fastdds/rtps/transport/UDPv4TransportDescriptor.h>
#include <fastdds/rtps/transport/shared_mem/SharedMemTransportDescriptor.h>
#include <fastdds/rtps/transport/test_UDPv4TransportDescriptor.h>
#include <fastrtps/utils/IPLocator.h>
#include <fastrtps/xmlparser/XMLProfileManager.h>

#include <memory>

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

bool transportFromName(const std::string& name, Transport& t) noexcept {
  for (Transport candidate : {Transport::kIntraprocess, Transport::kDataSharing,
                              Transport::kSharedMemory, Transport::kUdpLoopback}) {
    if (name == transportName(candidate)) {
      t = candidate;
      return true;
    }
  }
  return false;
}

void setIntraprocessDelivery(Transport transport) {
  eprosima::fastrtps::LibrarySettingsAttributes library;
  library.intraprocess_delivery = transport == Transport::kIntraprocess
                                      ? eprosima::fastrtps::INTRAPROCESS_FULL
                                      : eprosima::fastrtps::INTRAPROCESS_OFF;
  eprosima::fastrtps::xmlparser::XMLProfileManager::library_settings(library);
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

}  // namespace

eprosima::fastdds::dds::DomainParticipantQos transportParticipantQos(Transport transport,
                                                                     int drop_data_percent) {
  using eprosima::fastrtps::rtps::IPLocator;
  using eprosima::fastrtps::rtps::Locator_t;
  eprosima::fastdds::dds::DomainParticipantQos qos;
  qos.transport().use_builtin_transports = false;
  if (transport != Transport::kUdpLoopback) {
    qos.transport().user_transports.push_back(
        std::make_shared<eprosima::fastdds::rtps::SharedMemTransportDescriptor>());
    return qos;
  }
  if (drop_data_percent > 0) {
    auto lossy = loopbackUdp<eprosima::fastdds::rtps::test_UDPv4TransportDescriptor>();
    lossy->dropDataMessagesPercentage = static_cast<std::uint8_t>(drop_data_percent);
    qos.transport().user_transports.push_back(lossy);
  } else {
    qos.transport().user_transports.push_back(
        loopbackUdp<eprosima::fastdds::rtps::UDPv4TransportDescriptor>());
  }
  Locator_t loopback;
  loopback.kind = LOCATOR_KIND_UDPv4;
  IPLocator::setIPv4(loopback, 127, 0, 0, 1);
  qos.wire_protocol().builtin.initialPeersList.push_back(loopback);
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
