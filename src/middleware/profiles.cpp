#include "coop/middleware/profiles.hpp"

#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <fastdds/dds/domain/DomainParticipantFactory.hpp>
#include <fastdds/dds/domain/qos/DomainParticipantQos.hpp>
#include <fastdds/dds/publisher/Publisher.hpp>
#include <fastdds/dds/publisher/qos/DataWriterQos.hpp>
#include <fastdds/dds/subscriber/Subscriber.hpp>
#include <fastdds/dds/subscriber/qos/DataReaderQos.hpp>
#include <fstream>
#include <limits>
#include <mutex>
#include <regex>
#include <set>
#include <sstream>
#include <string>

#include "coop/middleware/fastdds_compat.hpp"
#include "coop/middleware/transports.hpp"

namespace coop::dds {
namespace {

namespace fdds = eprosima::fastdds::dds;
using fdds::DomainParticipantFactory;

// Writer and reader profiles are read through a publisher and a subscriber (both versions' one
// public XML lookup), of a participant that is never enabled: it has no RTPS participant, so no
// threads, no transport and no traffic. Made once per process, the first time a set is loaded
// or a participant made, with the factory's auto-enable off only while it is created.
struct ProfileProbe {
  fdds::Publisher* publisher = nullptr;
  fdds::Subscriber* subscriber = nullptr;
};

// Fast DDS loads the file its variable names by itself, with its own reader: 2.9's refuses the
// elements written as Fast DDS 3 reads them, logging an error for each, and either version then
// logs our own load of that file's transports as duplicates. The programs load the file
// themselves (resolveProfileFile, compat::profileTextForThisVersion), so Fast DDS's own load
// runs with the variable hidden; it is put back for the processes this one starts. Called
// before any Fast DDS thread exists, so nothing reads the environment meanwhile.
void loadFastDdsDefaultsWithoutTheVariable(DomainParticipantFactory* factory) {
  const char* set = std::getenv(compat::kDefaultProfilesVariable);
  const std::string saved = set != nullptr ? set : "";
  if (set != nullptr) {
    ::unsetenv(compat::kDefaultProfilesVariable);
  }
  factory->load_profiles();
  if (set != nullptr) {
    ::setenv(compat::kDefaultProfilesVariable, saved.c_str(), 1);
  }
}

const ProfileProbe& profileProbe() {
  static ProfileProbe probe;
  static std::once_flag once;
  std::call_once(once, [] {
    auto* factory = DomainParticipantFactory::get_instance();
    loadFastDdsDefaultsWithoutTheVariable(factory);
    fdds::DomainParticipantFactoryQos qos;
    factory->get_qos(qos);
    fdds::DomainParticipantFactoryQos disabled = qos;
    disabled.entity_factory().autoenable_created_entities = false;
    factory->set_qos(disabled);
    fdds::DomainParticipant* participant = factory->create_participant(
        0, fdds::PARTICIPANT_QOS_DEFAULT, nullptr, fdds::StatusMask::none());
    factory->set_qos(qos);
    if (participant != nullptr) {
      probe.publisher = participant->create_publisher(fdds::PUBLISHER_QOS_DEFAULT, nullptr,
                                                      fdds::StatusMask::none());
      probe.subscriber = participant->create_subscriber(fdds::SUBSCRIBER_QOS_DEFAULT, nullptr,
                                                        fdds::StatusMask::none());
    }
    if (probe.publisher == nullptr || probe.subscriber == nullptr) {
      throw ProfileError(
          "Fast DDS could not make the participant that reads writer and reader "
          "profiles");
    }
  });
  return probe;
}

bool writerProfile(const std::string& name, fdds::DataWriterQos& qos) {
  return compat::ok(profileProbe().publisher->get_datawriter_qos_from_profile(name, qos));
}

bool readerProfile(const std::string& name, fdds::DataReaderQos& qos) {
  return compat::ok(profileProbe().subscriber->get_datareader_qos_from_profile(name, qos));
}

// The profile_name attributes of a file, for the error that lists what is there.
std::set<std::string> profileNames(const std::string& text) {
  std::set<std::string> names;
  const std::regex attribute("profile_name\\s*=\\s*\"([^\"]+)\"");
  for (std::sregex_iterator it(text.begin(), text.end(), attribute), end; it != end; ++it) {
    names.insert((*it)[1].str());
  }
  return names;
}

// Fast DDS keeps the profiles of a process for its whole life and logs an error for every
// profile of a text loaded again (a test process loads a set per test): each text goes in once.
// False when Fast DDS rejected the text; a rejected text is tried again on the next call.
bool loadTextOnce(DomainParticipantFactory& factory, const std::string& text) {
  static std::mutex mutex;
  static std::set<std::string> loaded;
  std::lock_guard<std::mutex> lock(mutex);
  if (loaded.count(text) != 0) {
    return true;
  }
  if (!compat::ok(factory.load_XML_profiles_string(text.c_str(), text.size()))) {
    return false;
  }
  loaded.insert(text);
  return true;
}

}  // namespace

std::string resolveProfileFile(const std::string& cli_file, const std::string& fallback) {
  if (!cli_file.empty()) {
    return cli_file;
  }
  // Fast DDS 3 reads FASTDDS_DEFAULT_PROFILES_FILE and 2.9 FASTRTPS_DEFAULT_PROFILES_FILE:
  // either names the file, the one of the running version first.
  for (const char* variable : {compat::kDefaultProfilesVariable, "FASTDDS_DEFAULT_PROFILES_FILE",
                               "FASTRTPS_DEFAULT_PROFILES_FILE"}) {
    if (const char* env = std::getenv(variable); env != nullptr && *env != '\0') {
      return env;
    }
  }
  return fallback;
}

void loadProfileSet(const ProfileSelection& s) {
  std::ifstream in(s.file);
  if (!in) {
    throw ProfileError(s.file + ": cannot be opened (missing or unreadable profile file)");
  }
  std::stringstream text;
  text << in.rdbuf();
  profileProbe();  // before the file: the probe's participant takes the default QoS
  auto* factory = DomainParticipantFactory::get_instance();
  const std::string for_this_version = compat::profileTextForThisVersion(text.str());
  if (!loadTextOnce(*factory, for_this_version)) {
    throw ProfileError(s.file +
                       ": Fast DDS rejected the file (not well-formed XML, or not a profiles file; "
                       "Fast DDS logged the reason above)");
  }
  const std::set<std::string> names = profileNames(text.str());
  fdds::DomainParticipantQos participant;
  fdds::DataWriterQos writer;
  fdds::DataReaderQos reader;
  // Fast DDS answers for every file loaded so far; the set must be in this file's own names.
  const bool found = names.count(s.name) != 0 && names.count(s.name + ".writer") != 0 &&
                     names.count(s.name + ".reader") != 0 &&
                     compat::ok(factory->get_participant_qos_from_profile(s.name, participant)) &&
                     writerProfile(s.name + ".writer", writer) &&
                     readerProfile(s.name + ".reader", reader);
  if (!found) {
    std::string sets;
    for (const std::string& n : names) {
      if (names.count(n + ".writer") != 0 && names.count(n + ".reader") != 0) {
        sets += (sets.empty() ? "" : ", ") + n;
      }
    }
    throw ProfileError(s.file + ": profile '" + s.name +
                       "' is not defined (a set needs <participant profile_name=\"" + s.name +
                       "\">, <data_writer profile_name=\"" + s.name +
                       ".writer\"> and <data_reader profile_name=\"" + s.name +
                       ".reader\">); this file defines: " + (sets.empty() ? "none" : sets));
  }
}

namespace {

// The kinds of topic the set refines in its file: each NAME.<kind>.writer or .reader, <kind>
// being the last part of a topic name (participant.hpp). The file is the one declaration of
// them; the runtime's topology names the topics.
std::set<std::string> refinedKinds(const ProfileSelection& s) {
  std::ifstream in(s.file);
  std::stringstream text;
  text << in.rdbuf();
  std::set<std::string> kinds;
  const std::string prefix = s.name + ".";
  for (const std::string& name : profileNames(text.str())) {
    for (const std::string end : {".writer", ".reader"}) {
      if (name.size() > prefix.size() + end.size() && name.compare(0, prefix.size(), prefix) == 0 &&
          name.compare(name.size() - end.size(), end.size(), end) == 0) {
        const std::string kind =
            name.substr(prefix.size(), name.size() - prefix.size() - end.size());
        if (kind.find('.') == std::string::npos) {
          kinds.insert(kind);
        }
      }
    }
  }
  return kinds;
}

// Folds one writer/reader pair into the summary: reliable only if every pair is, the tightest
// deadline, the shallowest history.
void fold(const fdds::DataWriterQos& writer, const fdds::DataReaderQos& reader,
          ProfileSummary& summary) {
  summary.reliable =
      summary.reliable && writer.reliability().kind == fdds::RELIABLE_RELIABILITY_QOS;
  const auto& period = writer.deadline().period;
  if (period != compat::kInfinite) {
    const double d = period.to_ns() * 1e-9;
    summary.deadline_s = summary.deadline_s == 0.0 ? d : std::min(summary.deadline_s, d);
  }
  summary.history_depth =
      std::min({summary.history_depth, writer.history().depth, reader.history().depth});
}

}  // namespace

ProfileSummary summarizeProfileSet(const ProfileSelection& s) {
  fdds::DataWriterQos writer;
  fdds::DataReaderQos reader;
  if (!writerProfile(s.name + ".writer", writer)) {
    throw ProfileError(s.file + ": profile '" + s.name + ".writer' is not loaded");
  }
  if (!readerProfile(s.name + ".reader", reader)) {
    throw ProfileError(s.file + ": profile '" + s.name + ".reader' is not loaded");
  }
  ProfileSummary summary;
  summary.reliable = true;
  summary.history_depth = std::numeric_limits<int>::max();
  fold(writer, reader, summary);
  for (const std::string& kind : refinedKinds(s)) {
    fdds::DataWriterQos w = writer;
    fdds::DataReaderQos r = reader;
    const std::string base = s.name + "." + kind;
    const bool has_writer = writerProfile(base + ".writer", w);
    const bool has_reader = readerProfile(base + ".reader", r);
    if (has_writer || has_reader) {
      fold(w, r, summary);
    }
  }
  const QosOverride& o = s.overrides;
  summary.reliable = o.reliability.empty()
                         ? summary.reliable
                         : o.reliability == reliabilityName(Reliability::kReliable);
  summary.history_depth = o.history_depth > 0 ? o.history_depth : summary.history_depth;
  summary.deadline_s =
      o.deadline_s > 0.0 && summary.deadline_s > 0.0 ? o.deadline_s : summary.deadline_s;
  return summary;
}

bool dataSharingOf(const ProfileSelection& s, const std::string& kind) {
  if (!s.overrides.transport.empty()) {
    return s.overrides.transport == transportName(Transport::kDataSharing);
  }
  fdds::DataWriterQos writer;
  fdds::DataReaderQos reader;
  const std::string refined = s.name + "." + kind;
  if (!writerProfile(refined + ".writer", writer) && !writerProfile(s.name + ".writer", writer)) {
    throw ProfileError(s.file + ": profile '" + s.name + ".writer' is not loaded");
  }
  if (!readerProfile(refined + ".reader", reader) && !readerProfile(s.name + ".reader", reader)) {
    throw ProfileError(s.file + ": profile '" + s.name + ".reader' is not loaded");
  }
  return writer.data_sharing().kind() != fdds::DataSharingKind::OFF &&
         reader.data_sharing().kind() != fdds::DataSharingKind::OFF;
}

const char* reliabilityName(Reliability r) noexcept {
  switch (r) {
    case Reliability::kReliable:
      return "reliable";
    case Reliability::kBestEffort:
      break;
  }
  return "best_effort";
}

namespace {
constexpr parameter::WordTable<Reliability, 2> kReliabilities{
    {Reliability::kBestEffort, Reliability::kReliable}, reliabilityName};
}  // namespace

bool reliabilityFromName(const std::string& name, Reliability& r) noexcept {
  return kReliabilities.fromWord(name, r);
}

const std::vector<std::string>& reliabilityNames() {
  static const std::vector<std::string> names = kReliabilities.words();
  return names;
}

const std::vector<QosParameterRow>& qosParameterRows() {
  using parameter::Kind;
  using parameter::Rule;
  static const std::vector<QosParameterRow> rows = {
      {QosParameter::kTransport, "transport", "--transport",
       Rule{Kind::kWord, "", {}, transportNames()},
       "Replace the set's transport: intraprocess, shared_memory, data_sharing (the two with "
       "shared memory for discovery) or udp_loopback"},
      {QosParameter::kReliability, "reliability", "--reliability",
       Rule{Kind::kWord, "", {}, reliabilityNames()}, "best_effort or reliable"},
      {QosParameter::kHistoryDepth, "history_depth", "--history-depth",
       Rule{Kind::kInteger, "", parameter::closed(1, kMaxHistoryDepth), {}}, "KEEP_LAST depth"},
      {QosParameter::kDeadline, "deadline_ms", "--deadline-ms",
       Rule{Kind::kNumber, "ms", parameter::positiveUpTo(1e3 * kMaxDeadlineS, "an hour"), {}},
       "Deadline period of the topics whose profile declares one"},
      // Experiment files call it a loss, which is what it makes of the link.
      {QosParameter::kDropPercent, "loss_percent", "--drop-percent",
       Rule{Kind::kInteger, "%", parameter::closed(0, 100), {}},
       "Share of data messages dropped by Fast DDS's test UDPv4 transport (needs --transport "
       "udp_loopback)"},
  };
  return rows;
}

const QosParameterRow& qosParameterRow(QosParameter id) {
  for (const QosParameterRow& row : qosParameterRows()) {
    if (row.id == id) {
      return row;
    }
  }
  throw std::logic_error("a QoS parameter without a row");
}

namespace {

// "QoS override deadline_ms=7e6: must be in (0, 3.6e+06] ms, found '7e+06'": the row's check, for
// overrides set in code rather than read from a file or a command line.
void checkByRow(QosParameter id, const std::string& written) {
  const QosParameterRow& row = qosParameterRow(id);
  const parameter::Checked c = parameter::check(row.rule, written);
  if (!c.accepted()) {
    throw ProfileError(std::string("QoS override ") + row.key + ": " + c.problem);
  }
}

}  // namespace

void checkQosOverride(const QosOverride& o) {
  auto fail = [](const std::string& field, const std::string& value, const std::string& why) {
    throw ProfileError("QoS override " + field + "=" + value + ": " + why);
  };
  // Unset fields (empty, 0, -1) keep the profile's value and are not checked.
  const std::string& t = o.transport;
  if (!t.empty()) {
    checkByRow(QosParameter::kTransport, t);
  }
  if (!o.reliability.empty()) {
    checkByRow(QosParameter::kReliability, o.reliability);
  }
  if (o.history_depth != 0) {
    checkByRow(QosParameter::kHistoryDepth, std::to_string(o.history_depth));
  }
  if (o.deadline_s != 0.0) {
    checkByRow(QosParameter::kDeadline, parameter::shortestText(1e3 * o.deadline_s));
  }
  if (o.drop_data_percent != -1) {
    checkByRow(QosParameter::kDropPercent, std::to_string(o.drop_data_percent));
  }
  const std::string lease_bound = parameter::shortestText(kMaxLivelinessLeaseS);
  if (!(o.liveliness_lease_s >= 0.0) || o.liveliness_lease_s > kMaxLivelinessLeaseS) {
    fail("liveliness_lease_s", std::to_string(o.liveliness_lease_s),
         "expected a lease in (0, " + lease_bound + "] s");
  }
  if (o.liveliness_lease_s > 0.0 && !(o.liveliness_assert_period_s > 0.0 &&
                                      o.liveliness_assert_period_s < o.liveliness_lease_s)) {
    fail("liveliness_assert_period_s", std::to_string(o.liveliness_assert_period_s),
         "expected a period in (0, liveliness_lease_s " + std::to_string(o.liveliness_lease_s) +
             ") s");
  }
  if (o.drop_data_percent >= 0 && t != transportName(Transport::kUdpLoopback)) {
    fail("loss_percent", std::to_string(o.drop_data_percent),
         "the test transport that drops is UDP: it needs transport=udp_loopback");
  }
}

}  // namespace coop::dds
