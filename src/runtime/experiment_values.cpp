#include "coop/runtime/experiment_values.hpp"

namespace coop::runtime::experiment_values {

std::string shown(const YAML::Node& value) {
  if (!value.IsDefined() || value.IsNull()) {
    return "nothing";
  }
  if (value.IsScalar()) {
    return parameter::quoted(value.Scalar());
  }
  YAML::Emitter out;
  out << YAML::Flow << value;
  return out.c_str();
}

[[noreturn]] void reject(const YamlNode& value, const std::string& problem) {
  value.fail("", problem + ", found " + shown(value.raw()));
}

parameter::Checked checkedBy(const YamlNode& value, const parameter::Rule& rule) {
  if (!value.raw().IsScalar()) {
    value.fail("", parameter::mustBeMessage(rule, shown(value.raw())));
  }
  parameter::Checked c = parameter::check(rule, value.raw().Scalar());
  if (!c.accepted()) {
    value.fail("", c.problem);
  }
  return c;
}

std::string joined(const std::vector<std::string>& items) {
  std::string list;
  for (const std::string& item : items) {
    list += list.empty() ? item : ", " + item;
  }
  return list;
}

}  // namespace coop::runtime::experiment_values
