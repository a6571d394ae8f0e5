#include "coop/core/scenario/yaml_reader.hpp"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>

namespace coop {
namespace {

std::string describe(const YAML::Node& value) {
  if (!value.IsDefined() || value.IsNull()) {
    return "(empty)";
  }
  if (value.IsScalar()) {
    return "'" + value.Scalar() + "'";
  }
  if (value.IsSequence()) {
    return "a list";
  }
  return "a mapping";
}

}  // namespace

YamlNode YamlNode::loadFile(const std::string& path) {
  // A directory, a device or a pipe: /dev/zero would be read forever.
  std::error_code ignored;
  if (std::filesystem::exists(path, ignored) && !std::filesystem::is_regular_file(path, ignored)) {
    throw ConfigError(path + " is not a file");
  }
  std::ifstream probe(path);
  if (!probe) {
    throw ConfigError(path + ": cannot be opened (missing or unreadable)");
  }
  try {
    YAML::Node root = YAML::LoadFile(path);
    if (!root.IsMap()) {
      throw ConfigError(path + ": the top level must be a mapping of keys");
    }
    return YamlNode(root, path, "");
  } catch (const YAML::Exception& e) {
    std::ostringstream m;
    m << path << ": line " << (e.mark.line + 1) << ", column " << (e.mark.column + 1)
      << ": not valid YAML: " << e.msg;
    throw ConfigError(m.str());
  }
}

void YamlNode::override(const std::string& dotted_key, const std::string& value) {
  const std::string where = file_ + ": override " + dotted_key + "=" + value + ": ";
  YAML::Node parsed;
  try {
    parsed = YAML::Load(value);
  } catch (const YAML::Exception& e) {
    throw ConfigError(where + "the value is not valid YAML: " + e.msg);
  }
  std::vector<std::string> parts;
  std::size_t start = 0;
  while (start <= dotted_key.size()) {
    const std::size_t dot = dotted_key.find('.', start);
    parts.push_back(
        dotted_key.substr(start, dot == std::string::npos ? std::string::npos : dot - start));
    if (dot == std::string::npos) {
      break;
    }
    start = dot + 1;
  }
  // yaml-cpp nodes share their data, so walking copies of handles edits the tree itself.
  YAML::Node current = node_;
  for (std::size_t k = 0; k < parts.size(); ++k) {
    const std::string& part = parts[k];
    const bool is_index = !part.empty() && part.size() < 6 &&
                          part.find_first_not_of("0123456789") == std::string::npos;
    bool found = false;
    if (current.IsMap()) {
      found = current[part].IsDefined();
    } else if (current.IsSequence() && is_index) {
      found = std::stoul(part) < current.size();
    }
    if (!found) {
      throw ConfigError(where + "no such key '" + part + "' in the file");
    }
    // Copy-construction shares the tree's node, so assigning to it edits the tree.
    YAML::Node next = current.IsMap() ? current[part] : current[std::stoul(part)];
    if (k + 1 == parts.size()) {
      next = parsed;
    }
    current.reset(next);
  }
}

YamlNode::YamlNode(YAML::Node node, std::string file, std::string path)
    : node_(std::move(node)), file_(std::move(file)), path_(std::move(path)) {}

std::string YamlNode::keyPath(const std::string& key) const {
  if (path_.empty()) {
    return key;
  }
  if (!key.empty() && key.front() == '[') {
    return path_ + key;
  }
  return key.empty() ? path_ : path_ + "." + key;
}

void YamlNode::fail(const std::string& key, const std::string& problem) const {
  throw ConfigError(file_ + ": " + keyPath(key) + ": " + problem);
}

bool YamlNode::has(const std::string& key) const {
  return node_.IsMap() && node_[key].IsDefined() && !node_[key].IsNull();
}

YamlNode YamlNode::child(const std::string& key) const {
  if (!node_.IsMap()) {
    fail("", "expected a mapping, found " + describe(node_));
  }
  const YAML::Node value = node_[key];
  if (!value.IsDefined() || value.IsNull()) {
    fail(key, "missing (required)");
  }
  return YamlNode(value, file_, keyPath(key));
}

YamlNode YamlNode::element(std::size_t index) const {
  if (!node_.IsSequence() || index >= node_.size()) {
    fail("[" + std::to_string(index) + "]", "missing list element");
  }
  return YamlNode(node_[index], file_, keyPath("[" + std::to_string(index) + "]"));
}

std::size_t YamlNode::sequenceSize() const {
  if (!node_.IsSequence()) {
    fail("", "expected a list, found " + describe(node_));
  }
  return node_.size();
}

double YamlNode::numberAt(const YAML::Node& value, const std::string& key) const {
  if (!value.IsDefined() || value.IsNull()) {
    fail(key, "missing (required)");
  }
  if (!value.IsScalar()) {
    fail(key, "expected a number, found " + describe(value));
  }
  double result = 0.0;
  if (!YAML::convert<double>::decode(value, result) || !std::isfinite(result)) {
    fail(key, "expected a finite number, found " + describe(value));
  }
  return result;
}

double YamlNode::number(const std::string& key) const {
  if (!node_.IsMap()) {
    fail("", "expected a mapping, found " + describe(node_));
  }
  return numberAt(node_[key], key);
}

double YamlNode::positive(const std::string& key) const {
  const double v = number(key);
  if (!(v > 0.0)) {
    fail(key, "must be positive, found " + describe(node_[key]));
  }
  return v;
}

double YamlNode::nonNegative(const std::string& key) const {
  const double v = number(key);
  if (!(v >= 0.0)) {
    fail(key, "must not be negative, found " + describe(node_[key]));
  }
  return v;
}

double YamlNode::numberOr(const std::string& key, double fallback) const {
  return has(key) ? number(key) : fallback;
}

int YamlNode::integer(const std::string& key) const {
  const YAML::Node value = node_.IsMap() ? node_[key] : YAML::Node();
  const double v = numberAt(value, key);
  if (std::floor(v) != v || std::abs(v) > 1e9) {
    fail(key, "expected a whole number, found " + describe(value));
  }
  return static_cast<int>(v);
}

bool YamlNode::boolean(const std::string& key) const {
  const YAML::Node value = node_.IsMap() ? node_[key] : YAML::Node();
  if (!value.IsDefined() || value.IsNull()) {
    fail(key, "missing (required)");
  }
  bool result = false;
  if (!value.IsScalar() || !YAML::convert<bool>::decode(value, result)) {
    fail(key, "expected true or false, found " + describe(value));
  }
  return result;
}

std::string YamlNode::text(const std::string& key) const {
  const YAML::Node value = node_.IsMap() ? node_[key] : YAML::Node();
  if (!value.IsDefined() || value.IsNull()) {
    fail(key, "missing (required)");
  }
  if (!value.IsScalar()) {
    fail(key, "expected text, found " + describe(value));
  }
  return value.Scalar();
}

std::vector<double> YamlNode::numbers(const std::string& key) const {
  const YAML::Node value = node_.IsMap() ? node_[key] : YAML::Node();
  if (!value.IsDefined() || value.IsNull()) {
    fail(key, "missing (required)");
  }
  if (!value.IsSequence()) {
    fail(key, "expected a list of numbers, found " + describe(value));
  }
  std::vector<double> result;
  for (std::size_t k = 0; k < value.size(); ++k) {
    result.push_back(numberAt(value[k], key + "[" + std::to_string(k) + "]"));
  }
  return result;
}

Vec3 YamlNode::vec3(const std::string& key) const {
  const std::vector<double> v = numbers(key);
  if (v.size() != 3) {
    fail(key, "expected 3 numbers [x, y, z], found " + std::to_string(v.size()));
  }
  return {v[0], v[1], v[2]};
}

void YamlNode::allowOnly(std::initializer_list<const char*> known) const {
  allowOnly(std::vector<std::string>(known.begin(), known.end()));
}

void YamlNode::allowOnly(const std::vector<std::string>& known) const {
  if (!node_.IsMap()) {
    fail("", "expected a mapping, found " + describe(node_));
  }
  for (const auto& entry : node_) {
    if (!entry.first.IsScalar()) {  // a YAML complex key ("? ...") names no parameter
      fail("", "expected plain names as keys, found a key that is " + describe(entry.first));
    }
    const std::string key = entry.first.as<std::string>();
    if (std::find(known.begin(), known.end(), key) == known.end()) {
      std::string list;
      for (const std::string& k : known) {
        list += (list.empty() ? "" : ", ") + k;
      }
      fail(key, "unknown key (expected one of: " + list + ")");
    }
  }
}

}  // namespace coop
