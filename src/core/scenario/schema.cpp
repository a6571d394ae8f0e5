#include "coop/core/scenario/schema.hpp"

#include <cmath>

namespace coop::schema {
namespace {

std::string valueText(const YAML::Node& raw) {
  if (raw.IsDefined() && raw.IsScalar()) {
    return parameter::quoted(raw.Scalar());
  }
  return raw.IsDefined() && raw.IsSequence() ? "a list" : "(none)";
}

}  // namespace

namespace detail {

void outOfRange(const YamlNode& node, const std::string& key, const YAML::Node& raw,
                const Range& range, const char* unit) {
  parameter::Rule rule;
  rule.unit = unit;
  rule.range = range;
  node.fail(key, parameter::mustBeMessage(rule, valueText(raw)));
}

std::vector<double> numbersIn(const YamlNode& node, const std::string& key, const Range& range,
                              const char* unit) {
  const std::vector<double> values = node.numbers(key);
  const YAML::Node raw = node.raw()[key];
  for (std::size_t k = 0; k < values.size(); ++k) {
    if (!range.contains(values[k])) {
      outOfRange(node, key + "[" + std::to_string(k) + "]", raw[k], range, unit);
    }
  }
  return values;
}

std::vector<std::vector<double>> rowsIn(const YamlNode& node, const std::string& key,
                                        std::size_t width, const Range& range, const char* unit) {
  const YamlNode list = node.child(key);
  std::vector<std::vector<double>> rows;
  for (std::size_t i = 0; i < list.sequenceSize(); ++i) {
    const YAML::Node raw = list.raw()[i];
    const std::string at = "[" + std::to_string(i) + "]";
    if (!raw.IsSequence() || (width != 0 && raw.size() != width)) {
      list.fail(at, width == 3 ? "expected [x, y, z]" : "expected a list of numbers");
    }
    std::vector<double> row;
    for (std::size_t j = 0; j < raw.size(); ++j) {
      double v = 0.0;
      const std::string element = at + "[" + std::to_string(j) + "]";
      if (!raw[j].IsScalar() || !YAML::convert<double>::decode(raw[j], v) || !std::isfinite(v)) {
        list.fail(element, "expected a finite number, found " + valueText(raw[j]));
      }
      if (!range.contains(v)) {
        outOfRange(list, element, raw[j], range, unit);
      }
      row.push_back(v);
    }
    rows.push_back(row);
  }
  return rows;
}

int wordIndex(const YamlNode& node, const std::string& key, Words words) {
  const std::string text = node.text(key);
  parameter::Rule rule{parameter::Kind::kWord, "", {}, {}};
  for (int k = 0; words[k] != nullptr; ++k) {
    if (text == words[k]) {
      return k;
    }
    rule.words.emplace_back(words[k]);
  }
  node.fail(key, parameter::mustBeMessage(rule, parameter::quoted(text)));
}

void emitNumbers(YAML::Emitter& out, const double* values, std::size_t count) {
  out << YAML::Flow << YAML::BeginSeq;
  for (std::size_t k = 0; k < count; ++k) {
    out << shortestText(values[k]);
  }
  out << YAML::EndSeq;
}

}  // namespace detail
}  // namespace coop::schema
