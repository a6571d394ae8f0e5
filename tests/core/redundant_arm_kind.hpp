#pragma once
// The test-only four-joint arm (redundant_arm.hpp) as an arm kind a scenario names,
// "redundant_test": its row is all a new kind adds (arm_kind.hpp). For the core and the runtime
// tests alike.

#include <fstream>
#include <memory>
#include <string>
#include <vector>

#include "coop/core/scenario/arm_kind.hxx"
#include "redundant_arm.hpp"
#include "test_support.hpp"

namespace coop::test {

inline std::string redundantWorkspaceProblem(const Scenario&, std::size_t, const Vec3& point) {
  const RedundantArm arm;
  RedundantArm::JointVector q = RedundantArm::JointVector::Zero();
  if (!arm.inverseKinematics(point, q)) {
    return "out of reach";
  }
  return isRegularAt(arm, q) ? "" : "too close to a singular pose";
}

inline std::unique_ptr<ArmPlant> redundantPlant(const Scenario& s) {
  TorqueLimits<4> limits;
  limits.max_abs_n_m = RedundantArm::JointVector::Constant(5.0);
  return std::make_unique<ArmPlantOf<RedundantArm>>(
      RedundantArm(RedundantArmParameters{}, s.plant_model_error ? 0.9 : 1.0), RedundantArm(),
      plantConfigFor<4>(s, JointFriction<4>{}, limits));
}

inline std::unique_ptr<ArmController> redundantController(const Scenario& s,
                                                          const CommunicationGraph& graph,
                                                          std::size_t agent) {
  return std::make_unique<ArmControllerOf<RedundantArm>>(RedundantArm(), graph,
                                                         agentControllerConfig(s, agent));
}

/// Declares the kind once per process.
inline void registerRedundantArmKind() {
  static const bool registered = [] {
    registerArmKind({"redundant_test", "a four-joint arm for tests", 4, redundantWorkspaceProblem,
                     redundantPlant, redundantController});
    return true;
  }();
  (void)registered;
}

/// The shipped centralized case on arms of `kind`: a variant in `dir` that names only the kind.
inline Scenario centralizedOnArmKind(const std::string& kind, const std::string& dir,
                                     const std::vector<std::string>& overrides) {
  registerRedundantArmKind();
  const std::string path = dir + "/" + kind + ".yaml";
  std::ofstream(path) << "extends: " << sourcePath("scenarios/centralized.yaml") << "\n"
                      << "arm_kind: " << kind << "\n";
  return loadScenario(path, overrides);
}

}  // namespace coop::test
