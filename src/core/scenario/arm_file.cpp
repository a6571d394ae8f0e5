#include "coop/core/scenario/arm_file.hpp"

#include "coop/core/scenario/yaml_reader.hpp"

namespace coop {
namespace {

Eigen::Vector3d positiveTriple(const YamlNode& node, const std::string& key, bool allow_zero) {
  const Vec3 v = node.vec3(key);
  for (int k = 0; k < 3; ++k) {
    if (allow_zero ? v(k) < 0.0 : v(k) <= 0.0) {
      node.fail(
          key + "[" + std::to_string(k) + "]",
          std::to_string(v(k)) + (allow_zero ? " must not be negative" : " must be positive"));
    }
  }
  return v;
}

}  // namespace

PhantomOmniArmFile loadPhantomOmniArmFile(const std::string& path) {
  const YamlNode root = YamlNode::loadFile(path);
  root.allowOnly({"kinematics", "dynamics", "friction", "torque_limits_n_m",
                  "plant_model_error_scale", "min_jacobian_determinant_m3",
                  "elbow_relative_range_rad"});
  PhantomOmniArmFile file;
  file.path = path;
  PhantomOmniParameters& p = file.parameters;

  const YamlNode kinematics = root.child("kinematics");
  kinematics.allowOnly({"l1_m", "l2_m"});
  p.l1_m = kinematics.positive("l1_m");
  p.l2_m = kinematics.positive("l2_m");

  const YamlNode dynamics = root.child("dynamics");
  dynamics.allowOnly({"l3_m", "l5_m", "l6_m", "mass_a_kg", "mass_c_kg", "mass_be_kg", "mass_df_kg",
                      "inertia_kg_m2", "gravity_m_s2"});
  p.l3_m = dynamics.number("l3_m");  // offsets may be negative (counterweights)
  p.l5_m = dynamics.number("l5_m");
  p.l6_m = dynamics.number("l6_m");
  p.mass_a_kg = dynamics.positive("mass_a_kg");
  p.mass_c_kg = dynamics.positive("mass_c_kg");
  p.mass_be_kg = dynamics.positive("mass_be_kg");
  p.mass_df_kg = dynamics.positive("mass_df_kg");
  p.gravity_m_s2 = dynamics.nonNegative("gravity_m_s2");
  const YamlNode inertia = dynamics.child("inertia_kg_m2");
  inertia.allowOnly({"a_xx", "a_yy", "a_zz", "c_xx", "c_yy", "c_zz", "be_xx", "be_yy", "be_zz",
                     "df_xx", "df_yy", "df_zz", "base_yy"});
  p.inertia_a_xx = inertia.positive("a_xx");
  p.inertia_a_yy = inertia.positive("a_yy");
  p.inertia_a_zz = inertia.positive("a_zz");
  p.inertia_c_xx = inertia.positive("c_xx");
  p.inertia_c_yy = inertia.positive("c_yy");
  p.inertia_c_zz = inertia.positive("c_zz");
  p.inertia_be_xx = inertia.positive("be_xx");
  p.inertia_be_yy = inertia.positive("be_yy");
  p.inertia_be_zz = inertia.positive("be_zz");
  p.inertia_df_xx = inertia.positive("df_xx");
  p.inertia_df_yy = inertia.positive("df_yy");
  p.inertia_df_zz = inertia.positive("df_zz");
  p.inertia_base_yy = inertia.positive("base_yy");

  const YamlNode friction = root.child("friction");
  friction.allowOnly({"viscous_n_m_s_rad", "coulomb_n_m"});
  file.friction.viscous_n_m_s_rad = positiveTriple(friction, "viscous_n_m_s_rad", true);
  file.friction.coulomb_n_m = positiveTriple(friction, "coulomb_n_m", true);
  file.torque_limits.max_abs_n_m = positiveTriple(root, "torque_limits_n_m", false);
  file.plant_model_error_scale = root.positive("plant_model_error_scale");
  p.min_jacobian_determinant_m3 = root.positive("min_jacobian_determinant_m3");
  const std::vector<double> elbow = root.numbers("elbow_relative_range_rad");
  if (elbow.size() != 2 || !(elbow[0] < elbow[1])) {
    root.fail("elbow_relative_range_rad", "expected [min, max] with min < max");
  }
  file.elbow_relative_min_rad = elbow[0];
  file.elbow_relative_max_rad = elbow[1];
  return file;
}

}  // namespace coop
