#pragma once
// QoS built in code for one transport, for tests and the raw ping-pong baseline; programs use
// the XML profiles instead. Every choice keeps traffic on this machine.

#include <fastdds/dds/domain/qos/DomainParticipantQos.hpp>
#include <fastdds/dds/publisher/qos/DataWriterQos.hpp>
#include <fastdds/dds/subscriber/qos/DataReaderQos.hpp>
#include <string>
#include <vector>

namespace coop::dds {

enum class Transport {
  kIntraprocess,  // same process, delivered without a transport (library setting)
  kDataSharing,   // same host, writer history shared with the reader
  kSharedMemory,  // same host, the shared-memory transport
  kUdpLoopback,   // UDPv4 bound to 127.0.0.1, unicast discovery, no multicast
};

const char* transportName(Transport t) noexcept;
/// The transport of a name transportName gives; false for any other text.
bool transportFromName(const std::string& name, Transport& t) noexcept;
/// Every transport's name, in the order the command line and the docs give them.
const std::vector<std::string>& transportNames();

/// Turns Fast DDS's process-wide intraprocess delivery on (kIntraprocess) or off (any other).
/// Fast DDS 3 cannot change it while a participant of the process exists: then it throws
/// std::runtime_error, unless the delivery already is the one asked for.
void setIntraprocessDelivery(Transport transport);

/// The participant QoS of a transport: shared memory (also for intraprocess and data sharing,
/// which need a transport for discovery), or UDPv4 bound to 127.0.0.1 with unicast discovery.
/// `drop_data_percent` >= 0 (UDP only) uses Fast DDS's test UDPv4 transport, dropping each
/// data message it sends with that probability [%] (0: the same transport class, nothing
/// dropped, so a loss sweep compares like with like); < 0: the plain UDPv4 transport.
eprosima::fastdds::dds::DomainParticipantQos transportParticipantQos(Transport transport,
                                                                     int drop_data_percent = -1,
                                                                     int domain_id = 0);

/// Sets the process-wide intraprocess delivery (on only for kIntraprocess) and returns the
/// participant QoS; adjusts the writer and reader QoS (data sharing on only for kDataSharing).
/// Call before creating the participants of a run.
eprosima::fastdds::dds::DomainParticipantQos configureTransport(
    Transport transport, eprosima::fastdds::dds::DataWriterQos& writer,
    eprosima::fastdds::dds::DataReaderQos& reader);

}  // namespace coop::dds
