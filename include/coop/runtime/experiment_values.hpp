#pragma once
// What the parts of an experiment file's reader share (experiment_file.cpp reads the file,
// experiment_targets.cpp its loads and targets): a value as a message shows it, and the one
// format of a rejected value. Internal to the runtime.

#include <yaml-cpp/yaml.h>

#include <string>
#include <vector>

#include "coop/core/parameter/rule.hpp"
#include "coop/core/scenario/yaml_reader.hpp"
#include "coop/runtime/experiment_file.hpp"

namespace coop::runtime {
namespace experiment_values {

/// How a value looks in a message: scalars quoted as written, lists and mappings in flow style,
/// so the reader can find it in the file.
std::string shown(const YAML::Node& value);

/// Fails at the value's own key path, naming the value as written, in the one format of every
/// rejected value (parameter/rule.hpp): "<problem>, found <value>".
[[noreturn]] void reject(const YamlNode& value, const std::string& problem);

/// A scalar of the file read by its rule; a list, or a value the rule refuses, fails at its key.
parameter::Checked checkedBy(const YamlNode& value, const parameter::Rule& rule);

/// "a, b, c".
std::string joined(const std::vector<std::string>& items);

}  // namespace experiment_values

/// The loads' names, in the table's order, and their meaning for the condition's help.
std::vector<std::string> experimentLoadNames();
std::string experimentLoadHelp();

/// `targets: {<load>: {<metric>_max: limit, <metric>_min: limit, ...}, ...}` into e.targets.
void readExperimentTargets(const YamlNode& root, Experiment& e);

}  // namespace coop::runtime
