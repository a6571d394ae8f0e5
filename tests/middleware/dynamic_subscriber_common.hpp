// What dynamic_subscriber.cpp (Fast DDS 2.9) and dynamic_subscriber_v3.cpp (Fast DDS 3) share:
// the command line, the shared-memory participant and main()'s life of the participant. Only
// the type lookup and the dynamic-types API differ between the versions; keeping the rest here
// keeps the two tools' arguments, messages and exit codes the same.
//
//   dynamic_subscriber <domain> <topic> <timeout_s>
//
// Exit 2 on bad arguments, 1 when no participant can be made, else what the version's
// readOneSample returns.

#pragma once

#include <chrono>
#include <cstdlib>
#include <fastdds/dds/domain/DomainParticipant.hpp>
#include <fastdds/dds/domain/DomainParticipantFactory.hpp>
#include <fastdds/dds/domain/qos/DomainParticipantQos.hpp>
#include <iostream>
#include <memory>
#include <sstream>
#include <string>

// The version's header names come from the compat header (header-only: the tool still links
// Fast DDS alone, never coop_idl).
#include "coop/middleware/fastdds_compat.hpp"

namespace coop_dynamic_subscriber {

struct Arguments {
  int domain = 0;
  std::string topic;
  double timeout_s = 0.0;
};

inline bool parseArguments(int argc, char** argv, Arguments& a) {
  if (argc != 4) {
    return false;
  }
  char* end = nullptr;
  const long domain = std::strtol(argv[1], &end, 10);
  if (*end != '\0' || domain < 0 || domain > 232) {
    return false;
  }
  a.domain = static_cast<int>(domain);
  a.topic = argv[2];
  a.timeout_s = std::strtod(argv[3], &end);
  if (*end != '\0' || !(a.timeout_s > 0.0)) {
    return false;
  }
  return true;
}

/// When the whole run must be over: `timeout_s` bounds the wait for the type and the sample
/// together, not each of them.
inline std::chrono::steady_clock::time_point deadlineOf(const Arguments& a) {
  using Clock = std::chrono::steady_clock;
  return Clock::now() +
         std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(a.timeout_s));
}

/// Shared memory only, as the profile sets of the test: no UDP, so no multicast on any
/// interface. A version adds its own TypeLookup settings to it.
inline eprosima::fastdds::dds::DomainParticipantQos sharedMemoryQos() {
  eprosima::fastdds::dds::DomainParticipantQos qos;
  qos.name("dynamic_subscriber");
  qos.transport().use_builtin_transports = false;
  qos.transport().user_transports.push_back(
      std::make_shared<coop::dds::compat::SharedMemDescriptor>());
  return qos;
}

/// Prints "type <name>" and then the fields `printFields(out)` writes, and returns the exit
/// status. The lines are collected first so that a field that cannot be decoded (false, the
/// reason on stderr) leaves stdout empty rather than half a sample.
template <typename PrintFields>
int printSample(const std::string& type_name, PrintFields printFields) {
  std::ostringstream out;
  out << "type " << type_name << '\n';
  if (!printFields(out)) {
    return 1;
  }
  std::cout << out.str() << std::flush;
  return 0;
}

/// main() of either tool: parses the arguments, makes a participant on `qos` whose listener is
/// a `Listener(topic, found)` filling a `Discovered`, and returns what
/// `readOneSample(participant, arguments, found)` returns. The listener is detached before the
/// participant goes, so no discovery callback runs on a listener being destroyed.
template <typename Discovered, typename Listener, typename ReadOneSample>
int run(int argc, char** argv, const eprosima::fastdds::dds::DomainParticipantQos& qos,
        ReadOneSample readOneSample) {
  namespace fdds = eprosima::fastdds::dds;
  Arguments a;
  if (!parseArguments(argc, argv, a)) {
    std::cerr << "dynamic_subscriber: error: usage: dynamic_subscriber <domain 0..232> <topic> "
                 "<timeout_s > 0>\n";
    return 2;
  }
  Discovered found;
  Listener listener(a.topic, found);
  auto* factory = fdds::DomainParticipantFactory::get_instance();
  fdds::DomainParticipantQos prepared = qos;
  coop::dds::compat::prepareTransports(prepared);  // as the project's own participants
  fdds::DomainParticipant* participant =
      factory->create_participant(static_cast<fdds::DomainId_t>(a.domain), prepared, &listener);
  if (participant == nullptr) {
    std::cerr << "dynamic_subscriber: cannot create a participant on domain " << a.domain << "\n";
    return 1;
  }
  const int status = readOneSample(*participant, a, found);
  participant->set_listener(nullptr);
  participant->delete_contained_entities();
  factory->delete_participant(participant);
  return status;
}

}  // namespace coop_dynamic_subscriber
