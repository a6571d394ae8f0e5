#include "coop/core/scenario/schema.hpp"

#include <charconv>
#include <cstdio>

namespace coop::schema {
namespace {

std::string readable(double v) {
  char buffer[32];
  std::snprintf(buffer, sizeof(buffer), "%g", v);
  return buffer;
}

std::string valueText(const YAML::Node& raw) {
  if (raw.IsDefined() && raw.IsScalar()) {
    return "'" + raw.Scalar() + "'";
  }
  return raw.IsDefined() && raw.IsSequence() ? "a list" : "(none)";
}

}  // namespace

std::string Range::text(const char* unit) const {
  std::string t;
  if (min == -kInfinity && max == kInfinity) {
    t = "any finite number";
  } else if (max == kInfinity) {
    t = (min_open ? "above " : "at least ") + readable(min);
  } else if (min == -kInfinity) {
    t = (max_open ? "below " : "at most ") + readable(max);
  } else {
    t = (min_open ? "(" : "[") + readable(min) + ", " + readable(max) + (max_open ? ")" : "]");
  }
  return unit != nullptr && *unit != '\0' ? t + " " + unit : t;
}

std::string shortestText(double value) {
  char buffer[32];
  const auto result = std::to_chars(buffer, buffer + sizeof(buffer), value);
  return std::string(buffer, result.ptr);
}

namespace detail {

void outOfRange(const YamlNode& node, const std::string& key, const YAML::Node& raw,
                const Range& range, const char* unit) {
  node.fail(key, "must be " +
                     std::string(range.max == kInfinity || range.min == -kInfinity ? "" : "in ") +
                     range.text(unit) + ", found " + valueText(raw));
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
  std::string list;
  for (int k = 0; words[k] != nullptr; ++k) {
    if (text == words[k]) {
      return k;
    }
    list += (list.empty() ? "" : ", ") + std::string(words[k]);
  }
  node.fail(key, "'" + text + "' is not one of: " + list);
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
