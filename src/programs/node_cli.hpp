#pragma once
// The command-line options every runtime program shares (simulator, agent, recorder, launcher),
// so the launcher can hand its own down unchanged.

#include <CLI/CLI.hpp>
#include <atomic>
#include <csignal>
#include <iostream>
#include <set>
#include <string>
#include <utility>
#include <variant>
#include <vector>

#include "command_line.hpp"
#include "coop/core/scenario/scenario.hpp"
#include "coop/core/scenario/yaml_reader.hpp"
#include "coop/middleware/profiles.hpp"
#include "coop/middleware/security.hpp"
#include "coop/middleware/shared_memory.hpp"
#include "coop/middleware/transports.hpp"
#include "coop/runtime/options.hpp"
#include "coop/runtime/runtime.hpp"
#include "data_dir.hpp"

namespace coop::runtime {

/// A secure set needs the folder of its files; the option on a set without security is a
/// mistake worth naming (the variable is not: it may be set for every run).
inline void checkSecurityDir(const dds::ProfileSelection& p, bool option_given) {
  const bool secure = dds::profileSetDeclaresSecurity(p);
  if (secure && p.security_dir.empty()) {
    throw dds::ProfileError(p.file + ": profile '" + p.name +
                            "' declares DDS Security: give its files with --security-dir DIR or "
                            "COOP_SECURITY_DIR (scripts/make_security.sh --out DIR makes them)");
  }
  if (!secure && option_given) {
    throw dds::ProfileError("--security-dir " + p.security_dir + ": profile '" + p.name + "' of " +
                            p.file +
                            " declares no DDS Security (docs/security.md names the "
                            "sets that do)");
  }
}

struct NodeCli;

/// One option of a node's command line that is not a QoS override, declared once: its flag, the
/// member it sets, its rule (parameter/rule.hpp) and its help. The options, their checks and
/// NodeCli::arguments are all made from these rows.
struct NodeOptionRow {
  const char* flag;
  std::variant<int NodeCli::*, double NodeCli::*, std::string NodeCli::*> value;
  parameter::Rule rule;
  const char* help;
};
const std::vector<NodeOptionRow>& nodeOptionRows();

struct NodeCli {
  std::string scenario;
  std::vector<std::string> overrides;
  std::string profiles_file;
  std::string profile;  // empty: the mode's default
  // The defaults are the runtime's own (Options), so a node started by hand and one started by
  // the launcher agree.
  int domain = Options{}.domain;
  std::string topic_prefix = Options{}.topic_prefix;
  std::string mode = modeName(Options{}.mode);
  double discovery_timeout_s = Options{}.discovery_timeout_s;
  double step_timeout_s = Options{}.step_timeout_s;
  std::string stats_out;
  dds::QosOverride qos;      // experiments: one QoS choice changed on the whole profile set
  std::string security_dir;  // the secure sets' files (scripts/make_security.sh)
  double deadline_ms = 0.0;

  /// `node_program`: one node's program (simulator, agent, recorder), which also takes
  /// --stats-out; the launcher writes every node's statistics into the run folder itself.
  void add(CLI::App& app, bool node_program = true) {
    app.add_option("scenario", scenario, "Scenario YAML file (see scenarios/)")
        ->required()
        ->check(CLI::ExistingFile);
    app.add_option("--set", overrides, "Override a scenario value (dotted.key=value; repeatable)")
        ->allow_extra_args(false);
    app.add_option("--profiles", profiles_file,
                   "Fast DDS profile file (default: $FASTRTPS_DEFAULT_PROFILES_FILE, else "
                   "profiles/coop.xml)");
    app.add_option("--profile", profile,
                   "Profile set in that file (default: shm_best_effort in real time; in lockstep, "
                   "reliable between processes and lockstep_best_effort within one)");
    for (const NodeOptionRow& row : nodeOptionRows()) {
      std::visit([&](auto member) { addRowOption(app, row, this->*member); }, row.value);
    }
    if (node_program) {
      app.add_option("--stats-out", stats_out, "Write this node's timing statistics (JSON) here");
    }
    app.add_option("--security-dir", security_dir,
                   "DDS Security files of the secure profile sets, made by "
                   "scripts/make_security.sh (default: $COOP_SECURITY_DIR)")
        ->check(CLI::ExistingDirectory);
    addQosOverrides(app);
  }

  template <class T>
  static CLI::Option* addRowOption(CLI::App& app, const NodeOptionRow& row, T& value) {
    CLI::Option* option = app.add_option(row.flag, value, row.help);
    if (row.rule.kind != parameter::Kind::kText) {
      option->check(programs::checkedBy(row.rule));
    }
    return option;
  }

  // Every QoS override from its row (dds::qosParameterRows): flag, help and check (whose text in
  // --help gives the range and unit).
  void addQosOverrides(CLI::App& app) {
    const char* group = "QoS overrides (every topic of the profile set)";
    for (const dds::QosParameterRow& row : dds::qosParameterRows()) {
      CLI::Option* option = addQosOption(app, row.id, row.flag, row.help);
      option->group(group)->check(programs::checkedBy(row.rule));
      if (row.rule.kind != parameter::Kind::kWord) {
        option->default_str("");  // unset: the profile's own value
      }
    }
    app.add_flag("--type-information", qos.type_information,
                 "Fast DDS 2.9: announce each type's TypeInformation, for tools that read the "
                 "topics without generated code (other vendors refuse it; Fast DDS 3 always "
                 "announces it)")
        ->group(group);
  }

  CLI::Option* addQosOption(CLI::App& app, dds::QosParameter id, const char* flag,
                            const std::string& help) {
    switch (id) {
      case dds::QosParameter::kTransport:
        return app.add_option(flag, qos.transport, help);
      case dds::QosParameter::kReliability:
        return app.add_option(flag, qos.reliability, help);
      case dds::QosParameter::kHistoryDepth:
        return app.add_option(flag, qos.history_depth, help);
      case dds::QosParameter::kDeadline:
        return app.add_option(flag, deadline_ms, help);
      case dds::QosParameter::kDropPercent:
        break;
    }
    return app.add_option(flag, qos.drop_data_percent, help);
  }

  static std::string textOf(int v) { return std::to_string(v); }
  static std::string textOf(double v) { return parameter::shortestText(v); }
  static std::string textOf(const std::string& v) { return v; }

  /// A QoS override's value as its flag takes it; "" when it is not given.
  std::string qosText(dds::QosParameter id) const {
    switch (id) {
      case dds::QosParameter::kTransport:
        return qos.transport;
      case dds::QosParameter::kReliability:
        return qos.reliability;
      case dds::QosParameter::kHistoryDepth:
        return qos.history_depth > 0 ? std::to_string(qos.history_depth) : "";
      case dds::QosParameter::kDeadline:
        return deadline_ms > 0.0 ? parameter::shortestText(deadline_ms) : "";
      case dds::QosParameter::kDropPercent:
        break;
    }
    return qos.drop_data_percent >= 0 ? std::to_string(qos.drop_data_percent) : "";
  }

  /// Arguments that reproduce these options, for a child program.
  std::vector<std::string> arguments() const {
    std::vector<std::string> a{scenario};
    for (const std::string& o : overrides) {
      a.insert(a.end(), {"--set", o});
    }
    if (!profiles_file.empty()) {
      a.insert(a.end(), {"--profiles", profiles_file});
    }
    if (!profile.empty()) {
      a.insert(a.end(), {"--profile", profile});
    }
    if (!security_dir.empty()) {
      a.insert(a.end(), {"--security-dir", dds::resolveSecurityDir(security_dir)});
    }
    for (const NodeOptionRow& row : nodeOptionRows()) {
      a.insert(a.end(), {row.flag, std::visit([&](auto member) { return textOf(this->*member); },
                                              row.value)});
    }
    for (const dds::QosParameterRow& row : dds::qosParameterRows()) {
      const std::string value = qosText(row.id);
      if (!value.empty()) {
        a.insert(a.end(), {row.flag, value});
      }
    }
    if (qos.type_information) {
      a.push_back("--type-information");
    }
    return a;
  }

  /// Loads the scenario and the profile set; throws ConfigError / ProfileError naming the file.
  /// `one_process`: every participant is a thread of this process. Intraprocess delivery is a
  /// synchronous call into the reader's history, which the lockstep window keeps from
  /// overflowing, so best effort loses nothing there and the default lockstep set is
  /// lockstep_best_effort (Debian's libfastrtps makes `reliable` several times slower:
  /// docs/benchmarks.md, Benchmarks of the runtime).
  Options options(const std::string& default_profiles_file, bool one_process = false) const {
    Options o;
    o.scenario_path = scenario;
    o.overrides = overrides;
    o.profiles.file = dds::resolveProfileFile(profiles_file, default_profiles_file);
    const char* lockstep_default = one_process ? "lockstep_best_effort" : "reliable";
    modeFromName(mode, o.mode);  // the command line took one of modeNames()
    o.profiles.name = !profile.empty()            ? profile
                      : o.mode == Mode::kLockstep ? lockstep_default
                                                  : "shm_best_effort";
    o.domain = domain;
    o.topic_prefix = topic_prefix;
    o.discovery_timeout_s = discovery_timeout_s;
    o.step_timeout_s = step_timeout_s;
    o.stats_file = stats_out;
    o.profiles.overrides = qos;
    o.profiles.overrides.deadline_s = 1e-3 * deadline_ms;
    dds::checkQosOverride(o.profiles.overrides);
    dds::loadProfileSet(o.profiles);
    o.profiles.security_dir = dds::resolveSecurityDir(security_dir);
    checkSecurityDir(o.profiles, !security_dir.empty());
    return o;
  }
};

inline const std::vector<NodeOptionRow>& nodeOptionRows() {
  using parameter::Kind;
  using parameter::Rule;
  const parameter::Range timeout = parameter::positiveUpTo(3600.0, "an hour");
  static const std::vector<NodeOptionRow> rows = {
      {"--domain", &NodeCli::domain,
       Rule{Kind::kInteger, "", parameter::closed(0, 232, "the RTPS port formula's domains"), {}},
       "DDS domain id"},
      {"--topic-prefix", &NodeCli::topic_prefix, Rule{Kind::kText, "", {}, {}},
       "Prefix of every topic name (keeps runs apart)"},
      {"--mode", &NodeCli::mode, Rule{Kind::kWord, "", {}, modeNames()},
       "lockstep (deterministic, as fast as possible) or realtime"},
      {"--discovery-timeout", &NodeCli::discovery_timeout_s, Rule{Kind::kNumber, "s", timeout, {}},
       "Time to wait for the peers"},
      {"--step-timeout", &NodeCli::step_timeout_s, Rule{Kind::kNumber, "s", timeout, {}},
       "Silence before giving up: in lockstep on one step's inputs, in real time on the "
       "simulator or the recorder (counted lost)"},
  };
  return rows;
}

/// The row of `flag`, for a program that takes the same option (coop experiment --domain).
inline const NodeOptionRow& nodeOptionRow(const std::string& flag) {
  for (const NodeOptionRow& row : nodeOptionRows()) {
    if (flag == row.flag) {
      return row;
    }
  }
  throw std::logic_error("no node option " + flag);
}

/// The stop flag a SIGINT or SIGTERM sets, so a node ends its loop and leaves DDS cleanly.
inline std::atomic<bool>& stopFlag() {
  static std::atomic<bool> flag{false};
  return flag;
}
inline void installStopHandlers() {
  std::signal(SIGINT, [](int) { stopFlag().store(true); });
  std::signal(SIGTERM, [](int) { stopFlag().store(true); });
}

/// profiles/coop.xml of the programs' files (data_dir.hpp).
inline std::string defaultProfilesFile() {
  return programs::dataDir() + "/profiles/coop.xml";
}

/// Runs `body`, turning the project's errors into a message and an exit code.
template <typename F>
int reportErrors(const char* program, F&& body) {
  try {
    body();
    return 0;
  } catch (const ConfigError& e) {
    std::cerr << program << ": error: " << e.what() << "\n";
    return 2;
  } catch (const dds::ProfileError& e) {
    std::cerr << program << ": error: " << e.what() << "\n";
    return 2;
  } catch (const std::exception& e) {
    std::cerr << program << ": error: " << e.what() << "\n";
    return 1;
  }
}

/// A node's main: `body` through reportErrors, then the shared-memory segments that appeared
/// meanwhile and that no live process maps are removed. Fast DDS leaves a port's segment behind
/// when the port was marked unhealthy before its last user closed it; `coop launch` sweeps the
/// same way when it ends, and the nodes do too for a launcher that was killed.
template <typename F>
int runNode(const char* program, F&& body) {
  const std::set<std::string> segments_before = dds::sharedMemorySegments();
  const int rc = reportErrors(program, std::forward<F>(body));
  dds::removeStaleSegments(segments_before);
  return rc;
}

}  // namespace coop::runtime
