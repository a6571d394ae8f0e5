#include "coop/runtime/experiment_file.hpp"

#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <iomanip>
#include <limits>
#include <map>
#include <sstream>
#include <stdexcept>
#include <string>
#include <variant>
#include <vector>

#include "coop/core/parameter/rule.hpp"
#include "coop/core/scenario/yaml_reader.hpp"
#include "coop/middleware/profiles.hpp"
#include "coop/middleware/transports.hpp"
#include "coop/runtime/experiment_values.hpp"
#include "coop/runtime/options.hpp"

namespace coop::runtime {
namespace {

using experiment_values::checkedBy;
using experiment_values::joined;
using experiment_values::reject;
using experiment_values::shown;

const std::vector<std::string> kDefaultProfiles = {"shm_best_effort"};

// The top-level numbers of a file.
const parameter::Rule kDurationRule{
    parameter::Kind::kNumber, "s", parameter::Range{0.0, parameter::kInfinity, true}, {}};
const parameter::Rule kRepeatsRule{parameter::Kind::kInteger, "", parameter::closed(1, 100), {}};

// The k-th element of a list, its key path in the dotted form overrides use ("scenarios.1").
YamlNode itemOf(const YamlNode& list, std::size_t k) {
  return YamlNode(list.raw()[k], list.file(), list.path() + "." + std::to_string(k));
}

// A list that must exist and hold at least one element.
std::size_t nonEmptyList(const YamlNode& value, const std::string& of_what) {
  if (!value.raw().IsSequence() || value.raw().size() == 0) {
    reject(value, "must be a non-empty list of " + of_what);
  }
  return value.raw().size();
}

std::string scalarOf(const YamlNode& value, const std::string& what) {
  if (!value.raw().IsScalar()) {
    reject(value, "must be " + what);
  }
  return value.raw().Scalar();
}

bool isLowerNameChar(char ch) {
  return (ch >= 'a' && ch <= 'z') || (ch >= '0' && ch <= '9') || ch == '_' || ch == '-';
}

bool isProfileNameChar(char ch) {
  return (ch >= 'a' && ch <= 'z') || (ch >= 'A' && ch <= 'Z') || (ch >= '0' && ch <= '9') ||
         ch == '_';
}

bool isNameOf(const std::string& text, bool (*allowed)(char)) {
  if (text.empty()) {
    return false;
  }
  for (const char ch : text) {
    if (!allowed(ch)) {
      return false;
    }
  }
  return true;
}

std::string nameOf(const YamlNode& value, bool (*allowed)(char), const std::string& pattern) {
  const std::string text = scalarOf(value, "a name matching " + pattern);
  if (!isNameOf(text, allowed)) {
    reject(value, "must be a name matching " + pattern);
  }
  return text;
}

// Paths in the file are relative to the file's own folder, so an experiment can be run from
// anywhere.
std::string existingFile(const YamlNode& value, const std::filesystem::path& dir) {
  const std::string written = scalarOf(value, "a file path");
  if (written.empty()) {
    reject(value, "must be a file path");
  }
  const std::string resolved = (dir / written).lexically_normal().string();
  std::error_code ec;
  if (!std::filesystem::is_regular_file(resolved, ec)) {
    reject(value, "no such file: " + resolved);
  }
  return resolved;
}

void readScenarios(const YamlNode& root, const std::filesystem::path& dir, Experiment& e) {
  const YamlNode list = root.child("scenarios");
  const std::size_t n = nonEmptyList(list, "scenario files");
  for (std::size_t k = 0; k < n; ++k) {
    const YamlNode item = itemOf(list, k);
    const std::string resolved = existingFile(item, dir);
    for (std::size_t j = 0; j < e.scenarios.size(); ++j) {
      if (e.scenarios[j] == resolved) {
        reject(item, "is the same file as scenarios." + std::to_string(j));
      }
    }
    e.scenarios.push_back(resolved);
  }
}

void readProfiles(const YamlNode& root, Experiment& e) {
  if (!root.has("profiles")) {
    e.profiles = kDefaultProfiles;
    return;
  }
  const YamlNode list = root.child("profiles");
  const std::size_t n = nonEmptyList(list, "profile set names");
  for (std::size_t k = 0; k < n; ++k) {
    const YamlNode item = itemOf(list, k);
    const std::string name = nameOf(item, isProfileNameChar, "[A-Za-z0-9_]+");
    for (std::size_t j = 0; j < e.profiles.size(); ++j) {
      if (e.profiles[j] == name) {
        reject(item, "is listed twice (also profiles." + std::to_string(j) + ")");
      }
    }
    e.profiles.push_back(name);
  }
}

void readVariants(const YamlNode& root, Experiment& e) {
  if (!root.has("variants")) {
    return;
  }
  const YamlNode variants = root.child("variants");
  if (!variants.raw().IsMap()) {
    reject(variants, "must be a mapping of variant name -> list of overrides");
  }
  for (const auto& entry : variants.raw()) {
    const std::string name = entry.first.Scalar();
    const YamlNode list(entry.second, e.file, variants.path() + "." + name);
    if (!isNameOf(name, isLowerNameChar)) {
      list.fail("", "a variant name must match [a-z0-9_-]+, found " + parameter::quoted(name));
    }
    // An empty list is a named baseline: the scenario as it is.
    if (!list.raw().IsSequence()) {
      reject(list, "must be a list of scenario overrides \"dotted.key=value\"");
    }
    std::vector<std::string> overrides;
    for (std::size_t k = 0; k < list.raw().size(); ++k) {
      const YamlNode item = itemOf(list, k);
      const std::string text = scalarOf(item, "an override \"dotted.key=value\"");
      const std::size_t equals = text.find('=');
      if (equals == std::string::npos || equals == 0) {
        reject(item, "must be an override \"dotted.key=value\" with a non-empty key");
      }
      overrides.push_back(text);
    }
    e.variants[name] = overrides;
  }
}

std::string definedVariants(const Experiment& e) {
  std::vector<std::string> names;
  for (const auto& entry : e.variants) {
    names.push_back(entry.first);
  }
  return names.empty() ? "none are defined" : "defined: " + joined(names);
}

// One condition key of `fixed` and `matrix`, declared as a row: its rule (words, or a number in
// a range, with its unit), its help and the field of the conditions it sets. The QoS conditions
// are made from the command line's rows (dds::qosParameterRows), so a file and `coop launch`
// accept the same values and refuse them with the same words.
struct ConditionKey {
  using Field = std::variant<std::string ExperimentConditions::*, int ExperimentConditions::*,
                             double ExperimentConditions::*>;
  std::string name;
  parameter::Rule rule;
  Field field;
  std::string help;
  bool names_a_variant = false;  // the value is a key of the file's `variants`

  // Validates the value and writes it into the conditions.
  void apply(const YamlNode& v, const Experiment& e, ExperimentConditions& c) const {
    const parameter::Checked checked = checkedBy(v, rule);
    if (names_a_variant && e.variants.count(checked.word) == 0) {
      reject(v, "is not defined under variants (" + definedVariants(e) + ")");
    }
    std::visit([&](auto member) { assign(c.*member, checked); }, field);
  }
  static void assign(std::string& to, const parameter::Checked& c) { to = c.word; }
  static void assign(int& to, const parameter::Checked& c) { to = static_cast<int>(c.number); }
  static void assign(double& to, const parameter::Checked& c) { to = c.number; }
};

using Conditions = ExperimentConditions;

ConditionKey qosCondition(dds::QosParameter id, ConditionKey::Field field) {
  const dds::QosParameterRow& row = dds::qosParameterRow(id);
  return {row.key, row.rule, field, std::string(row.help) + " (" + row.flag + ")"};
}

// The one table of condition keys: `fixed` and `matrix` both read through it.
const std::vector<ConditionKey>& conditionKeys() {
  using dds::QosParameter;
  using parameter::Kind;
  using parameter::Rule;
  static const std::vector<ConditionKey> keys = {
      {"mode", Rule{Kind::kWord, "", {}, modeNames()}, &Conditions::mode,
       "how the nodes step (coop launch --mode)"},
      qosCondition(QosParameter::kTransport, &Conditions::transport),
      qosCondition(QosParameter::kReliability, &Conditions::reliability),
      qosCondition(QosParameter::kHistoryDepth, &Conditions::history_depth),
      qosCondition(QosParameter::kDeadline, &Conditions::deadline_ms),
      {"sensor_rate_hz",
       Rule{Kind::kNumber, "Hz", parameter::positiveUpTo(100000.0, "the control rate's bound"), {}},
       &Conditions::sensor_rate_hz, "the rate of the simulator's state (realtime.sensor_rate_hz)"},
      qosCondition(QosParameter::kDropPercent, &Conditions::loss_percent),
      {"delay_mean_s", Rule{Kind::kNumber, "s", parameter::closed(0.0, 10.0), {}},
       &Conditions::delay_mean_s, "the mean extra delay of the agents' channels (wall time)"},
      {"delay_amplitude_s",
       Rule{Kind::kNumber, "s", parameter::Range{0.0, parameter::kInfinity}, {}},
       &Conditions::delay_amplitude_s, "the delay's amplitude, at most its mean"},
      {"control_rate_hz",
       Rule{Kind::kNumber, "Hz", parameter::positiveUpTo(1e5, "the scenario's bound"), {}},
       &Conditions::control_rate_hz,
       "the control rate of the run and of its lockstep reference (timing.control_rate_hz)"},
      {"load", Rule{Kind::kWord, "", {}, experimentLoadNames()}, &Conditions::load,
       "what runs beside the cell: " + experimentLoadHelp()},
      {"variant", Rule{Kind::kText, "", {}, {}}, &Conditions::variant,
       "a key of variants: its scenario overrides", true},
  };
  return keys;
}

const ConditionKey* findConditionKey(const std::string& name) {
  for (const ConditionKey& key : conditionKeys()) {
    if (name == key.name) {
      return &key;
    }
  }
  return nullptr;
}

std::string knownConditionKeys() {
  return joined(experimentConditionKeys());
}

// One key of `fixed` (one value) or `matrix` (its list of values), each value validated.
struct Setting {
  const ConditionKey* key;
  YamlNode node;                 // the key's value in the file, e.g. at "matrix.loss_percent"
  std::vector<YamlNode> values;  // fixed: the value itself; matrix: the list's elements
};

Setting readSetting(const std::string& name, const YamlNode& value, bool as_list,
                    const Experiment& e) {
  Setting s{findConditionKey(name), value, {}};
  if (s.key == nullptr) {
    value.fail("", "unknown condition key (known: " + knownConditionKeys() + ")");
  }
  if (!as_list) {
    if (!value.raw().IsScalar()) {
      reject(value, "must be one value (lists of values go under matrix)");
    }
    s.values.push_back(value);
  } else {
    const std::size_t n = nonEmptyList(value, "values");
    for (std::size_t k = 0; k < n; ++k) {
      s.values.push_back(itemOf(value, k));
    }
  }
  ExperimentConditions scratch;
  for (std::size_t k = 0; k < s.values.size(); ++k) {
    s.key->apply(s.values[k], e, scratch);
    // A repeated value would silently run the same cell twice; `repeats` says that openly.
    for (std::size_t j = 0; j < k; ++j) {
      if (s.values[j].raw().Scalar() == s.values[k].raw().Scalar()) {
        reject(s.values[k], "repeats " + s.values[j].path() + " (use repeats for more runs)");
      }
    }
  }
  return s;
}

std::vector<Setting> readSettings(const YamlNode& root, const std::string& section, bool as_list,
                                  const Experiment& e) {
  std::vector<Setting> settings;
  if (!root.has(section)) {
    return settings;
  }
  const YamlNode map = root.child(section);
  if (!map.raw().IsMap()) {
    reject(map, std::string("must be a mapping of condition key -> ") +
                    (as_list ? "list of values" : "value"));
  }
  for (const auto& entry : map.raw()) {
    const std::string name = entry.first.Scalar();
    const YamlNode value(entry.second, e.file, section + "." + name);
    settings.push_back(readSetting(name, value, as_list, e));
  }
  return settings;
}

void rejectOverlap(const std::vector<Setting>& fixed, const std::vector<Setting>& matrix) {
  for (const Setting& f : fixed) {
    for (const Setting& m : matrix) {
      if (f.key == m.key) {
        reject(f.node, "is also varied under " + m.node.path() + " (" + shown(m.node.raw()) +
                           "); a key is either fixed or varied");
      }
    }
  }
}

// A cell being built, with the file value that set each condition key, for per-cell errors.
struct CellDraft {
  std::size_t index = 0;  // 1-based
  ExperimentCell cell;
  std::map<std::string, YamlNode> source;
};

std::string cellNumber(std::size_t index) {
  std::ostringstream number;
  number << 'c' << std::setw(3) << std::setfill('0') << index;
  return number.str();
}

std::string cellId(std::size_t index,
                   const std::vector<std::pair<std::string, std::string>>& varied) {
  std::string id = cellNumber(index);
  for (const auto& [key, value] : varied) {
    id += "-" + key + "=" + value;
  }
  // The id names the run's folder: keep it to characters every file system and shell takes.
  for (char& ch : id) {
    const bool safe = isProfileNameChar(ch) || ch == '.' || ch == '=' || ch == '-';
    if (!safe) {
      ch = '_';
    }
  }
  return id;
}

// "cell c004 (delay_mean_s=0.1, delay_amplitude_s=0.2)": the varied values as written.
std::string cellLabel(const CellDraft& d) {
  std::string label = "cell " + cellNumber(d.index);
  std::string values;
  for (const auto& [key, value] : d.cell.varied) {
    values += (values.empty() ? "" : ", ") + key + "=" + value;
  }
  return values.empty() ? label : label + " (" + values + ")";
}

void applySetting(const Setting& s, const YamlNode& value, const Experiment& e, CellDraft& d) {
  s.key->apply(value, e, d.cell.conditions);
  d.source.insert_or_assign(s.key->name, value);
}

// The checks that need a whole cell: combinations that are each valid alone but not together.
void checkCell(const CellDraft& d) {
  const ExperimentConditions& c = d.cell.conditions;
  const std::string in_cell = " in " + cellLabel(d);
  if (c.mode == modeName(Mode::kLockstep)) {
    // Lockstep runs on simulated time: a wall-clock delay or a slower sensor means nothing there.
    const std::pair<const char*, double> realtime_only[] = {
        {"sensor_rate_hz", c.sensor_rate_hz},
        {"delay_mean_s", c.delay_mean_s},
        {"delay_amplitude_s", c.delay_amplitude_s}};
    for (const auto& [key, value] : realtime_only) {
      if (value != 0.0) {
        reject(d.source.at(key), "applies to realtime cells only, and mode is lockstep" + in_cell);
      }
    }
  }
  if (c.delay_amplitude_s > c.delay_mean_s) {
    const auto mean = d.source.find("delay_mean_s");
    const std::string mean_text =
        mean == d.source.end() ? "0, the default" : mean->second.raw().Scalar();
    reject(d.source.at("delay_amplitude_s"),
           "must not exceed delay_mean_s (" + mean_text + ")" + in_cell);
  }
  // Only the test UDP transport can drop messages; other transports would ignore the setting.
  const bool udp = c.transport == dds::transportName(dds::Transport::kUdpLoopback) ||
                   (c.transport.empty() && d.cell.profile.find("udp") != std::string::npos);
  if (c.loss_percent > 0 && !udp) {
    const std::string transport =
        c.transport.empty() ? "the profile set's transport" : "transport " + c.transport;
    reject(d.source.at("loss_percent"),
           "needs transport udp_loopback, or no transport and a profile set with \"udp\" in its "
           "name; the cell has " +
               transport + " and profile set " + d.cell.profile + in_cell);
  }
}

// Builds one cell: the defaults, then `fixed`, then this matrix combination.
ExperimentCell buildCell(const Experiment& e, const std::vector<Setting>& fixed,
                         const std::vector<Setting>& matrix, const std::vector<std::size_t>& choice,
                         CellDraft d) {
  if (e.scenarios.size() > 1) {
    d.cell.varied.emplace_back("scenario",
                               std::filesystem::path(d.cell.scenario_file).stem().string());
  }
  if (e.profiles.size() > 1) {
    d.cell.varied.emplace_back("profile", d.cell.profile);
  }
  for (const Setting& f : fixed) {
    applySetting(f, f.values.front(), e, d);
  }
  for (std::size_t k = 0; k < matrix.size(); ++k) {
    const YamlNode& value = matrix[k].values[choice[k]];
    applySetting(matrix[k], value, e, d);
    d.cell.varied.emplace_back(matrix[k].key->name, value.raw().Scalar());
  }
  if (!d.cell.conditions.variant.empty()) {
    d.cell.overrides = e.variants.at(d.cell.conditions.variant);
  }
  d.cell.id = cellId(d.index, d.cell.varied);
  checkCell(d);
  return d.cell;
}

std::vector<ExperimentCell> expandCells(const Experiment& e, const std::vector<Setting>& fixed,
                                        const std::vector<Setting>& matrix) {
  std::size_t combinations = 1;
  for (const Setting& m : matrix) {
    combinations *= m.values.size();
  }
  std::vector<ExperimentCell> cells;
  for (const std::string& scenario : e.scenarios) {
    for (const std::string& profile : e.profiles) {
      for (std::size_t n = 0; n < combinations; ++n) {
        // Count in mixed radix with the last matrix key as the lowest digit, so the first key
        // varies slowest.
        std::vector<std::size_t> choice(matrix.size());
        std::size_t rest = n;
        for (std::size_t k = matrix.size(); k-- > 0;) {
          choice[k] = rest % matrix[k].values.size();
          rest /= matrix[k].values.size();
        }
        CellDraft d;
        d.index = cells.size() + 1;
        d.cell.scenario_file = scenario;
        d.cell.profile = profile;
        cells.push_back(buildCell(e, fixed, matrix, choice, std::move(d)));
      }
    }
  }
  return cells;
}

void readProfilesFile(const YamlNode& root, const std::filesystem::path& dir, Experiment& e) {
  if (!root.has("profiles_file")) {
    return;
  }
  const YamlNode file = root.child("profiles_file");
  // "" asks for the default profiles file, the same as leaving the key out.
  if (scalarOf(file, "a file path").empty()) {
    return;
  }
  e.profiles_file = existingFile(file, dir);
}

// The top-level switches.
const parameter::Rule kSwitchRule{parameter::Kind::kWord, "", {}, {"true", "false"}};
// The command line's edits of the file, as a scenario takes them ("repeats=1").
void applyOverrides(YamlNode& root, const std::vector<std::string>& overrides) {
  for (const std::string& o : overrides) {
    const std::size_t equals = o.find('=');
    if (equals == std::string::npos || equals == 0) {
      throw ConfigError(root.file() + ": override '" + o + "': expected key.path=value");
    }
    root.override(o.substr(0, equals), o.substr(equals + 1));
  }
}

}  // namespace

std::vector<std::string> experimentConditionKeys() {
  std::vector<std::string> names;
  for (const ConditionKey& key : conditionKeys()) {
    names.push_back(key.name);
  }
  return names;
}

std::vector<ExperimentConditionRow> experimentConditionRows() {
  std::vector<ExperimentConditionRow> rows;
  for (const ConditionKey& key : conditionKeys()) {
    rows.push_back(
        {key.name, key.names_a_variant ? "a key of variants" : key.rule.allowed(), key.help});
  }
  return rows;
}

Experiment loadExperiment(const std::string& path, const std::vector<std::string>& overrides) {
  YamlNode root = YamlNode::loadFile(path);
  applyOverrides(root, overrides);
  root.allowOnly({"name", "description", "duration_s", "repeats", "scenarios", "profiles",
                  "profiles_file", "variants", "fixed", "matrix", "cyclictest", "targets"});
  Experiment e;
  e.file = path;
  e.overrides = overrides;
  const std::filesystem::path dir = std::filesystem::path(path).parent_path();
  e.name = nameOf(root.child("name"), isLowerNameChar, "[a-z0-9_-]+");
  if (root.has("description")) {
    e.description = scalarOf(root.child("description"), "text");
  }
  e.duration_s = checkedBy(root.child("duration_s"), kDurationRule).number;
  if (root.has("repeats")) {
    e.repeats = static_cast<int>(checkedBy(root.child("repeats"), kRepeatsRule).number);
  }
  readScenarios(root, dir, e);
  readProfiles(root, e);
  readProfilesFile(root, dir, e);
  readVariants(root, e);
  if (root.has("cyclictest")) {
    e.cyclictest = checkedBy(root.child("cyclictest"), kSwitchRule).word == "true";
  }
  readExperimentTargets(root, e);
  const std::vector<Setting> fixed = readSettings(root, "fixed", false, e);
  const std::vector<Setting> matrix = readSettings(root, "matrix", true, e);
  rejectOverlap(fixed, matrix);
  e.cells = expandCells(e, fixed, matrix);
  return e;
}

}  // namespace coop::runtime
