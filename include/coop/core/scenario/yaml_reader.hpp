#pragma once
// Reading configuration files with errors that name the file, the key and the value. Every
// loader in the scenario room goes through this one reader.

#include <yaml-cpp/yaml.h>

#include <initializer_list>
#include <stdexcept>
#include <string>
#include <vector>

#include "coop/core/math/types.hpp"

namespace coop {

/// A configuration problem: `what()` reads "<file>: <key.path>: <problem>".
class ConfigError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// A view of one YAML mapping with its file and key path, for messages.
class YamlNode {
 public:
  /// Loads a file; throws ConfigError when it is missing or not valid YAML.
  static YamlNode loadFile(const std::string& path);
  /// Replaces the value at a dotted key path ("plant.coulomb_smoothing_rad_s", list elements as
  /// "agents.0.grasp_offset_m") with `value` parsed as YAML. The key must already exist, so a
  /// misspelt override is an error. Throws ConfigError naming the override.
  void override(const std::string& dotted_key, const std::string& value);
  YamlNode(YAML::Node node, std::string file, std::string path);

  const std::string& file() const noexcept { return file_; }
  const std::string& path() const noexcept { return path_; }
  const YAML::Node& raw() const noexcept { return node_; }
  bool has(const std::string& key) const;

  YamlNode child(const std::string& key) const;  // required mapping or value
  YamlNode element(std::size_t index) const;     // of a sequence
  std::size_t sequenceSize() const;              // requires a sequence

  double number(const std::string& key) const;       // any finite number
  double positive(const std::string& key) const;     // finite, > 0
  double nonNegative(const std::string& key) const;  // finite, >= 0
  double numberOr(const std::string& key, double fallback) const;
  int integer(const std::string& key) const;
  bool boolean(const std::string& key) const;
  std::string text(const std::string& key) const;
  Vec3 vec3(const std::string& key) const;  // [x, y, z]
  std::vector<double> numbers(const std::string& key) const;

  /// Rejects keys outside `known`, so a misspelt key is an error, not a silent default.
  void allowOnly(std::initializer_list<const char*> known) const;
  void allowOnly(const std::vector<std::string>& known) const;

  [[noreturn]] void fail(const std::string& key, const std::string& problem) const;

 private:
  std::string keyPath(const std::string& key) const;
  double numberAt(const YAML::Node& value, const std::string& key) const;

  YAML::Node node_;
  std::string file_;
  std::string path_;
};

}  // namespace coop
