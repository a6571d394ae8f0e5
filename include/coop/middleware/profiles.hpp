#pragma once
// Fast DDS XML profiles (profiles/*.xml). A profile set NAME is three XML profiles: the
// participant profile NAME, the data-writer profile NAME.writer and the data-reader profile
// NAME.reader. Every participant of a run uses one set.

#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#include "coop/core/parameter/rule.hpp"

namespace coop::dds {

class ProfileError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// The reliability an override sets on every topic, with its one word table.
enum class Reliability { kBestEffort, kReliable };
/// "best_effort" or "reliable": the command line's and the experiment files' word.
const char* reliabilityName(Reliability r) noexcept;
/// The reliability of a word reliabilityName gives; false for any other text.
bool reliabilityFromName(const std::string& name, Reliability& r) noexcept;
/// The words, in the enumeration's order, of which the override's row (qosParameterRows,
/// below) is made; the overrides' bounds follow.
const std::vector<std::string>& reliabilityNames();
constexpr int kMaxHistoryDepth = 10000;
constexpr double kMaxDeadlineS = 3600.0;
constexpr double kMaxLivelinessLeaseS = 3600.0;

/// The QoS overrides a user sets by name, on the command line and in experiment files.
enum class QosParameter { kTransport, kReliability, kHistoryDepth, kDeadline, kDropPercent };

/// One of them, declared once: the command line's option, the experiment files' key, their
/// checks and their error messages are all made from its row.
struct QosParameterRow {
  QosParameter id;
  const char* key;   // in experiment files and messages
  const char* flag;  // on the command line
  parameter::Rule rule;
  const char* help;
};
const std::vector<QosParameterRow>& qosParameterRows();
const QosParameterRow& qosParameterRow(QosParameter id);

/// Changes to a profile set's QoS for one run, for experiments that vary one choice at a time
/// (coop experiment). Left at its default, a field keeps what the profile says.
struct QosOverride {
  /// "" | intraprocess | shared_memory | data_sharing | udp_loopback: the participant's
  /// transport built in code (transports.hpp), data sharing on only for data_sharing.
  std::string transport;
  std::string reliability;  // "" | best_effort | reliable, on every topic
  int history_depth = 0;    // 0 | KEEP_LAST depth on every topic
  double deadline_s = 0.0;  // 0 | the period of every topic that declares a deadline
  /// -1: the plain UDPv4 transport; 0 .. 100: Fast DDS's test UDPv4 transport, dropping each
  /// data message with that probability [%] (udp_loopback only).
  int drop_data_percent = -1;
  /// No liveliness lease on any topic. For participants that share one process: they share its
  /// fate, so a lease only costs wake-ups, and Fast DDS 2.9 deadlocks creating a writer with a
  /// lease beside another participant of the same process (the liveliness protocols of the two
  /// lock each other's discovery mutex over intraprocess delivery).
  bool without_liveliness = false;
  /// 0 | an AUTOMATIC liveliness lease on every writer [s], asserted every
  /// liveliness_assert_period_s. Applied only where the Fast DDS version finds a dead writer by
  /// it (Participant::leaseFindsDeadWriters), never with without_liveliness. Readers request
  /// the same lease, so they match only writers that offer one (readers of other tools, whose
  /// requested lease is infinite, match these writers).
  double liveliness_lease_s = 0.0;
  double liveliness_assert_period_s = 0.0;
  /// Fast DDS 2.9: announce each type's TypeInformation in discovery, for tools that read the
  /// topics without generated code (tests/middleware/dynamic_subscriber.cpp). Off by default
  /// there, because other vendors refuse 2.9's (docs/dynamic_types.md); Fast DDS 3 always
  /// announces its own.
  bool type_information = false;

  bool any() const noexcept {
    return !transport.empty() || !reliability.empty() || history_depth > 0 || deadline_s > 0.0 ||
           drop_data_percent >= 0 || without_liveliness || liveliness_lease_s > 0.0 ||
           type_information;
  }
};

struct ProfileSelection {
  ProfileSelection() = default;
  ProfileSelection(std::string file_path, std::string set_name, QosOverride qos = {})
      : file(std::move(file_path)), name(std::move(set_name)), overrides(std::move(qos)) {}
  std::string file;  // the XML file
  std::string name;  // the profile set
  QosOverride overrides;
  /// Sets that declare DDS Security (security.hpp): the folder of the security files and the
  /// participant's identity name in it (simulator, agent_1, recorder). Other sets ignore both.
  std::string security_dir;
  std::string identity;
  /// The participant id (its ports); -1: Fast DDS takes the lowest free one.
  int participant_id = -1;
  /// A node of a run (or a test's stand-in for one): the participant is named
  /// runNodeName(identity), and the run's nodes count its endpoints in their discovery wait.
  bool run_node = false;

  /// This selection for the participant named `identity_name`.
  ProfileSelection as(std::string identity_name) const {
    ProfileSelection s = *this;
    s.identity = std::move(identity_name);
    return s;
  }
};

/// The participant name of a run's node: "coop-dds node " and its identity ("coop-dds node
/// agent_2"). Tools that list participants show it; a participant named otherwise is a
/// listener outside the run.
inline constexpr const char* kRunNodeNamePrefix = "coop-dds node ";
inline std::string runNodeName(const std::string& identity) {
  return kRunNodeNamePrefix + identity;
}
inline bool isRunNodeName(const std::string& name) {
  return name.rfind(kRunNodeNamePrefix, 0) == 0;
}

/// Throws ProfileError naming the field and value of an override that cannot apply.
void checkQosOverride(const QosOverride& o);

/// The file to use: `cli_file` if given, else FASTDDS_DEFAULT_PROFILES_FILE (Fast DDS 3's name)
/// or FASTRTPS_DEFAULT_PROFILES_FILE (2.9's) if set, else `fallback`.
std::string resolveProfileFile(const std::string& cli_file, const std::string& fallback);

/// Loads the file into Fast DDS and checks that the set's three profiles exist. Throws
/// ProfileError naming the file (missing, not XML, not a Fast DDS profile file) or the profile
/// (unknown name, listing the sets the file has).
void loadProfileSet(const ProfileSelection& selection);

/// What the set's writer profile says, for the checks a mode needs (lockstep needs reliability).
/// A set's QoS over all its topics (its NAME.writer / NAME.reader and their refinements).
struct ProfileSummary {
  bool reliable = false;    // every topic reliable
  double deadline_s = 0.0;  // the tightest deadline of any topic; none anywhere: 0
  int history_depth = 0;    // the shallowest KEEP_LAST depth, writers and readers
};
ProfileSummary summarizeProfileSet(const ProfileSelection& selection);
/// Whether the set delivers topics of `kind` (the last part of a topic's name: state, command,
/// ...) by data sharing: its writer and its reader profile for the kind (the set's own ones
/// where it refines none) both ask for it, or a transport override of data_sharing.
bool dataSharingOf(const ProfileSelection& selection, const std::string& kind);

}  // namespace coop::dds
