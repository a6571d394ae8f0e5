#include "coop/middleware/profiles.hpp"

#include <fastrtps/xmlparser/XMLProfileManager.h>

#include <algorithm>
#include <cstdlib>
#include <fastdds/dds/domain/DomainParticipantFactory.hpp>
#include <fastdds/dds/domain/qos/DomainParticipantQos.hpp>
#include <fstream>
#include <limits>
#include <regex>
#include <set>
#include <sstream>

namespace coop::dds {
namespace {

using eprosima::fastdds::dds::DomainParticipantFactory;
using eprosima::fastrtps::types::ReturnCode_t;

// The profile_name attributes of a file, for the error that lists what is there.
std::set<std::string> profileNames(const std::string& text) {
  std::set<std::string> names;
  const std::regex attribute("profile_name\\s*=\\s*\"([^\"]+)\"");
  for (std::sregex_iterator it(text.begin(), text.end(), attribute), end; it != end; ++it) {
    names.insert((*it)[1].str());
  }
  return names;
}

}  // namespace

std::string resolveProfileFile(const std::string& cli_file, const std::string& fallback) {
  if (!cli_file.empty()) {
    return cli_file;
  }
  if (const char* env = std::getenv("FASTRTPS_DEFAULT_PROFILES_FILE");
      env != nullptr && *env != '\0') {
    return env;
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
  auto* factory = DomainParticipantFactory::get_instance();
  if (factory->load_XML_profiles_file(s.file) != ReturnCode_t::RETCODE_OK) {
    throw ProfileError(s.file +
                       ": Fast DDS rejected the file (not well-formed XML, or not a profiles file; "
                       "Fast DDS logged the reason above)");
  }
  const std::set<std::string> names = profileNames(text.str());
  using eprosima::fastrtps::xmlparser::XMLP_ret;
  using eprosima::fastrtps::xmlparser::XMLProfileManager;
  eprosima::fastdds::dds::DomainParticipantQos participant;
  eprosima::fastrtps::PublisherAttributes writer;
  eprosima::fastrtps::SubscriberAttributes reader;
  // Fast DDS answers for every file loaded so far; the set must be in this file's own names.
  const bool found =
      names.count(s.name) != 0 && names.count(s.name + ".writer") != 0 &&
      names.count(s.name + ".reader") != 0 &&
      factory->get_participant_qos_from_profile(s.name, participant) == ReturnCode_t::RETCODE_OK &&
      XMLProfileManager::fillPublisherAttributes(s.name + ".writer", writer, false) ==
          XMLP_ret::XML_OK &&
      XMLProfileManager::fillSubscriberAttributes(s.name + ".reader", reader, false) ==
          XMLP_ret::XML_OK;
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

using eprosima::fastrtps::xmlparser::XMLP_ret;
using eprosima::fastrtps::xmlparser::XMLProfileManager;

// The kinds of topic a set may refine (the last part of a topic name; participant.hpp).
constexpr const char* kTopicKinds[] = {"state",   "external_wrench", "desired",  "reference",
                                       "command", "status",          "progress", "ready"};

// Folds one writer/reader pair into the summary: reliable only if every pair is, the tightest
// deadline, the shallowest history.
void fold(const eprosima::fastrtps::PublisherAttributes& writer,
          const eprosima::fastrtps::SubscriberAttributes& reader, ProfileSummary& summary) {
  summary.reliable = summary.reliable &&
                     writer.qos.m_reliability.kind == eprosima::fastrtps::RELIABLE_RELIABILITY_QOS;
  const auto& period = writer.qos.m_deadline.period;
  if (period != eprosima::fastrtps::c_TimeInfinite) {
    const double d = period.to_ns() * 1e-9;
    summary.deadline_s = summary.deadline_s == 0.0 ? d : std::min(summary.deadline_s, d);
  }
  summary.history_depth = std::min(
      {summary.history_depth, writer.topic.historyQos.depth, reader.topic.historyQos.depth});
}

}  // namespace

ProfileSummary summarizeProfileSet(const ProfileSelection& s) {
  eprosima::fastrtps::PublisherAttributes writer;
  eprosima::fastrtps::SubscriberAttributes reader;
  if (XMLProfileManager::fillPublisherAttributes(s.name + ".writer", writer, false) !=
      XMLP_ret::XML_OK) {
    throw ProfileError(s.file + ": profile '" + s.name + ".writer' is not loaded");
  }
  if (XMLProfileManager::fillSubscriberAttributes(s.name + ".reader", reader, false) !=
      XMLP_ret::XML_OK) {
    throw ProfileError(s.file + ": profile '" + s.name + ".reader' is not loaded");
  }
  ProfileSummary summary;
  summary.reliable = true;
  summary.history_depth = std::numeric_limits<int>::max();
  fold(writer, reader, summary);
  for (const char* kind : kTopicKinds) {
    eprosima::fastrtps::PublisherAttributes w = writer;
    eprosima::fastrtps::SubscriberAttributes r = reader;
    const std::string base = s.name + "." + kind;
    const bool has_writer =
        XMLProfileManager::fillPublisherAttributes(base + ".writer", w, false) == XMLP_ret::XML_OK;
    const bool has_reader =
        XMLProfileManager::fillSubscriberAttributes(base + ".reader", r, false) == XMLP_ret::XML_OK;
    if (has_writer || has_reader) {
      fold(w, r, summary);
    }
  }
  const QosOverride& o = s.overrides;
  summary.reliable = o.reliability.empty() ? summary.reliable : o.reliability == "reliable";
  summary.history_depth = o.history_depth > 0 ? o.history_depth : summary.history_depth;
  summary.deadline_s =
      o.deadline_s > 0.0 && summary.deadline_s > 0.0 ? o.deadline_s : summary.deadline_s;
  return summary;
}

void checkQosOverride(const QosOverride& o) {
  auto fail = [](const std::string& field, const std::string& value, const std::string& why) {
    throw ProfileError("QoS override " + field + "=" + value + ": " + why);
  };
  const std::string& t = o.transport;
  if (!t.empty() && t != "intraprocess" && t != "shared_memory" && t != "data_sharing" &&
      t != "udp_loopback") {
    fail("transport", t, "expected intraprocess, shared_memory, data_sharing or udp_loopback");
  }
  if (!o.reliability.empty() && o.reliability != "best_effort" && o.reliability != "reliable") {
    fail("reliability", o.reliability, "expected best_effort or reliable");
  }
  if (o.history_depth < 0 || o.history_depth > 10000) {
    fail("history_depth", std::to_string(o.history_depth), "expected 1 .. 10000");
  }
  if (!(o.deadline_s >= 0.0) || o.deadline_s > 3600.0) {
    fail("deadline_s", std::to_string(o.deadline_s), "expected a period in (0, 3600] s");
  }
  if (o.drop_data_percent < -1 || o.drop_data_percent > 100) {
    fail("drop_data_percent", std::to_string(o.drop_data_percent), "expected 0 .. 100");
  }
  if (o.drop_data_percent >= 0 && t != "udp_loopback") {
    fail("drop_data_percent", std::to_string(o.drop_data_percent),
         "the test transport that drops is UDP: it needs transport=udp_loopback");
  }
}

}  // namespace coop::dds
