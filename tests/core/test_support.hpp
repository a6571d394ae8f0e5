#pragma once
// Shared fixtures of the core tests: the shipped parameter files and the paper's geometry.

#include <gtest/gtest.h>

#include <fstream>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

#include "coop/core/math/quaternion.hpp"
#include "coop/core/model/grasp.hpp"
#include "coop/core/model/phantom_omni.hpp"
#include "coop/core/scenario/arm_file.hpp"

namespace coop::test {

/// Runs `construct` and expects std::invalid_argument whose message contains `needle`.
template <typename F>
void expectInvalidArgument(F&& construct, const std::string& needle) {
  try {
    construct();
    ADD_FAILURE() << "accepted what should fail with '" << needle << "'";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find(needle), std::string::npos) << e.what();
  }
}

/// A whole file as text (empty when it cannot be read).
inline std::string readFile(const std::string& path) {
  std::ifstream in(path);
  std::stringstream text;
  text << in.rdbuf();
  return text.str();
}

inline std::string sourcePath(const std::string& relative) {
  return std::string(COOP_SOURCE_DIR) + "/" + relative;
}

inline const PhantomOmniArmFile& shippedArm() {
  static const PhantomOmniArmFile file =
      loadPhantomOmniArmFile(sourcePath("scenarios/arms/phantom_omni.yaml"));
  return file;
}

/// The paper's three grasps (section IV.A), r = 0.05 m, identity relative orientation.
inline std::vector<GraspGeometry> paperGrasps() {
  const double r = 0.05;
  const double s = std::sqrt(3.0) / 2.0;
  std::vector<GraspGeometry> g(3);
  g[0].offset_object_m = Vec3(0.0, -r, 0.0);
  g[1].offset_object_m = Vec3(s * r, r / 2, 0.0);
  g[2].offset_object_m = Vec3(-s * r, r / 2, 0.0);
  return g;
}

}  // namespace coop::test
