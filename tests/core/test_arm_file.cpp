// The arm parameter file: the shipped one loads with docs/model.md's values, broken ones are
// refused with the file, key and value named.

#include <gtest/gtest.h>

#include <cstdio>
#include <fstream>
#include <regex>
#include <sstream>

#include "coop/core/scenario/arm_file.hpp"
#include "coop/core/scenario/yaml_reader.hpp"
#include "test_support.hpp"

namespace coop {
namespace {

std::string shippedText() {
  return test::readFile(test::sourcePath("scenarios/arms/phantom_omni.yaml"));
}

std::string writeTemp(const std::string& name, const std::string& text) {
  const std::string path = std::string(COOP_TEST_TMP_DIR) + "/" + name;
  std::ofstream(path) << text;
  return path;
}

std::string loadError(const std::string& name, const std::string& text) {
  const std::string path = writeTemp(name, text);
  try {
    loadPhantomOmniArmFile(path);
  } catch (const ConfigError& e) {
    return e.what();
  }
  return "(loaded without error)";
}

TEST(ArmFile, ShippedFileHoldsThePapersValues) {
  const PhantomOmniArmFile& arm = test::shippedArm();
  EXPECT_EQ(arm.parameters.l1_m, 0.135);
  EXPECT_EQ(arm.parameters.mass_be_kg, 0.2359);
  EXPECT_EQ(arm.parameters.inertia_base_yy, 11.87e-4);
  EXPECT_EQ(arm.torque_limits.max_abs_n_m, Vec3(0.30, 0.29, 0.20));
  EXPECT_EQ(arm.friction.viscous_n_m_s_rad, Vec3(0.002, 0.01, 0.01));
  EXPECT_EQ(arm.friction.coulomb_n_m, Vec3(0.02, 0.02, 0.002));
  EXPECT_EQ(arm.plant_model_error_scale, 0.8);
}

TEST(ArmFile, NamesTheFileKeyAndValueOfEveryProblem) {
  const std::string good = shippedText();
  struct Case {
    std::string name, from, to, expected;
  };
  const std::vector<Case> cases = {
      {"negative_mass.yaml", "mass_be_kg: 0.2359", "mass_be_kg: -0.2359",
       "negative_mass.yaml: dynamics.mass_be_kg: must be in (0, 100] kg, found '-0.2359'"},
      {"text_length.yaml", "l1_m: 0.135", "l1_m: long",
       "text_length.yaml: kinematics.l1_m: expected a finite number, found 'long'"},
      {"missing_key.yaml", "  l2_m: 0.135\n", "",
       "missing_key.yaml: kinematics.l2_m: missing (required)"},
      {"unknown_key.yaml", "plant_model_error_scale: 0.8", "plant_model_eror_scale: 0.8",
       "unknown_key.yaml: plant_model_eror_scale: unknown key"},
      {"short_list.yaml", "torque_limits_n_m: [0.30, 0.29, 0.20]",
       "torque_limits_n_m: [0.30, 0.29]", "short_list.yaml: torque_limits_n_m: expected 3 numbers"},
      {"zero_limit.yaml", "torque_limits_n_m: [0.30, 0.29, 0.20]",
       "torque_limits_n_m: [0.30, 0.0, 0.20]",
       "zero_limit.yaml: torque_limits_n_m[1]: must be in (0, 100] N m, found '0.0'"},
      {"inf.yaml", "a_yy: 0.001843e-4", "a_yy: .inf",
       "inf.yaml: dynamics.inertia_kg_m2.a_yy: expected a finite number, found '.inf'"},
      // Finite but implausible: each made every number of a run NaN before it had a range.
      {"huge_inertia.yaml", "be_xx: 11.09e-4", "be_xx: 1e308",
       "huge_inertia.yaml: dynamics.inertia_kg_m2.be_xx: must be in (0, 10] kg m^2, found "
       "'1e308'"},
      {"huge_scale.yaml", "plant_model_error_scale: 0.8", "plant_model_error_scale: 1e308",
       "huge_scale.yaml: plant_model_error_scale: must be in (0, 10], found '1e308'"},
      {"huge_offset.yaml", "l5_m: -0.0368", "l5_m: -1e308",
       "huge_offset.yaml: dynamics.l5_m: must be in [-10, 10] m, found '-1e308'"},
      {"heavy.yaml", "mass_a_kg: 0.0202", "mass_a_kg: 250",
       "heavy.yaml: dynamics.mass_a_kg: must be in (0, 100] kg, found '250'"},
      {"elbow.yaml", "elbow_relative_range_rad: [-0.81, 1.25]",
       "elbow_relative_range_rad: [1.25, -0.81]",
       "elbow.yaml: elbow_relative_range_rad: expected [min, max] with min <= max"},
      // Found by the CI fuzzing pass (tests/fuzz/regressions/arm_file/complex_key.yaml): a
      // YAML complex key ended the process with yaml-cpp's exception.
      {"complex_key.yaml", "  l1_m: 0.135\n", "  ? [l1_m]\n  : 0.135\n",
       "complex_key.yaml: kinematics: expected plain names as keys, found a key that is a list"},
  };
  for (const Case& c : cases) {
    std::string text = good;
    const auto at = text.find(c.from);
    ASSERT_NE(at, std::string::npos) << c.from;
    text.replace(at, c.from.size(), c.to);
    const std::string error = loadError(c.name, text);
    EXPECT_NE(error.find(c.expected), std::string::npos) << "got: " << error;
  }
}

// What emitPhantomOmniArm writes, readPhantomOmniArm reads back to the same values.
TEST(ArmFile, WritesWhatItReads) {
  const PhantomOmniArmFile& arm = test::shippedArm();
  YAML::Emitter out;
  emitPhantomOmniArm(out, arm);
  const std::string path = writeTemp("written_arm.yaml", std::string(out.c_str()) + "\n");
  const PhantomOmniArmFile again = loadPhantomOmniArmFile(path);
  EXPECT_EQ(again.parameters.inertia_c_zz, arm.parameters.inertia_c_zz);
  EXPECT_EQ(again.parameters.l5_m, arm.parameters.l5_m);
  EXPECT_EQ(again.friction.coulomb_n_m, arm.friction.coulomb_n_m);
  EXPECT_EQ(again.torque_limits.max_abs_n_m, arm.torque_limits.max_abs_n_m);
  EXPECT_EQ(again.elbow_relative_min_rad, arm.elbow_relative_min_rad);
  EXPECT_EQ(again.plant_model_error_scale, arm.plant_model_error_scale);
  YAML::Emitter twice;
  emitPhantomOmniArm(twice, again);
  EXPECT_STREQ(twice.c_str(), out.c_str());
}

TEST(ArmFile, RefusesMissingAndMalformedFiles) {
  try {
    loadPhantomOmniArmFile("/nonexistent/arm.yaml");
    FAIL();
  } catch (const ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("/nonexistent/arm.yaml: cannot be opened"),
              std::string::npos);
  }
  const std::string error = loadError("broken.yaml", "kinematics: [l1_m: 0.135\n");
  EXPECT_NE(error.find("broken.yaml: line"), std::string::npos) << error;
  EXPECT_NE(error.find("not valid YAML"), std::string::npos) << error;
}

}  // namespace
}  // namespace coop
