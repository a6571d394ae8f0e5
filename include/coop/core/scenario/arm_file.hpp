#pragma once
// The arm parameter file (scenarios/arms/*.yaml): the Phantom Omni's model constants, friction,
// torque limits and the plant's model-error scale.

#include <string>
#include <vector>

#include "coop/core/model/joint_effects.hpp"
#include "coop/core/model/phantom_omni.hpp"
#include "coop/core/scenario/schema.hpp"
#include "coop/core/scenario/yaml_reader.hpp"

namespace coop {

struct PhantomOmniArmFile {
  std::string path;
  PhantomOmniParameters parameters;
  JointFriction<3> friction;  // exact Coulomb sign here; a scenario may set a smoothing
  TorqueLimits<3> torque_limits;
  double plant_model_error_scale = 1.0;  // the plant uses this times M, C and G
  /// The device's elbow stops on q3 - q2 [rad]: a pose outside is outside the workspace.
  double elbow_relative_min_rad = 0.0;
  double elbow_relative_max_rad = 0.0;
};

/// Throws ConfigError naming the file, key and value on any missing, mistyped, non-physical or
/// unknown entry.
PhantomOmniArmFile loadPhantomOmniArmFile(const std::string& path);

/// Reads an arm from a mapping laid out as an arm file: the file's top level, or a scenario's
/// inline `arm:` (which the run folder's scenario.yaml carries). Same checks and messages.
PhantomOmniArmFile readPhantomOmniArm(const YamlNode& root);

/// Writes the arm as the mapping readPhantomOmniArm reads, every number exact.
void emitPhantomOmniArm(YAML::Emitter& out, const PhantomOmniArmFile& arm);

/// Every row of the arm's tables (key, unit, range, reason), for documentation and tests.
std::vector<schema::RowDescription> phantomOmniArmSchema();

}  // namespace coop
