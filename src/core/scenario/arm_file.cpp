#include "coop/core/scenario/arm_file.hpp"

#include <cmath>

namespace coop {
namespace {

using schema::closed;
using schema::Field;
using schema::positiveUpTo;
using schema::symmetric;
using Arm = PhantomOmniArmFile;

// Ranges. The Phantom Omni's published values (Cavusoglu et al.; docs/model.md) are links of
// 0.135 m, link masses of 0.02-0.24 kg and inertias of 5e-7 to 1.2e-3 kg m^2; the ceilings
// leave two to four orders of magnitude above them for other desktop arms, and refuse the
// values (1e308) that make every number of a run NaN.
constexpr const char* kLength = "a desktop arm's links are decimetres; 10 m is beyond any arm";
constexpr const char* kMass = "Omni links weigh 0.02-0.24 kg; 100 kg is 400 times the heaviest";
constexpr const char* kInertia =
    "Omni links are 5e-7 to 1.2e-3 kg m^2; 10 kg m^2 is four orders above the largest";
constexpr const char* kGravity = "0 (weightless) to about ten times Earth's";
constexpr const char* kFriction = "the paper's are 0.002-0.02; 10 is beyond any desktop joint";
constexpr const char* kTorque = "the Omni's motors give 0.2-0.3 N m; 100 N m is an industrial arm";

#define ARM(member) COOP_SCHEMA_AT(Arm, member)

const Field<Arm> kKinematics[] = {
    {"l1_m", "m", positiveUpTo(10.0, kLength), ARM(parameters.l1_m)},
    {"l2_m", "m", positiveUpTo(10.0, kLength), ARM(parameters.l2_m)},
};

// Centre-of-mass offsets may be negative (counterweights).
const Field<Arm> kDynamics[] = {
    {"l3_m", "m", symmetric(10.0, kLength), ARM(parameters.l3_m)},
    {"l5_m", "m", symmetric(10.0, kLength), ARM(parameters.l5_m)},
    {"l6_m", "m", symmetric(10.0, kLength), ARM(parameters.l6_m)},
    {"mass_a_kg", "kg", positiveUpTo(100.0, kMass), ARM(parameters.mass_a_kg)},
    {"mass_c_kg", "kg", positiveUpTo(100.0, kMass), ARM(parameters.mass_c_kg)},
    {"mass_be_kg", "kg", positiveUpTo(100.0, kMass), ARM(parameters.mass_be_kg)},
    {"mass_df_kg", "kg", positiveUpTo(100.0, kMass), ARM(parameters.mass_df_kg)},
    {"gravity_m_s2", "m/s^2", closed(0.0, 100.0, kGravity), ARM(parameters.gravity_m_s2)},
};

const Field<Arm> kInertias[] = {
    {"a_xx", "kg m^2", positiveUpTo(10.0, kInertia), ARM(parameters.inertia_a_xx)},
    {"a_yy", "kg m^2", positiveUpTo(10.0, kInertia), ARM(parameters.inertia_a_yy)},
    {"a_zz", "kg m^2", positiveUpTo(10.0, kInertia), ARM(parameters.inertia_a_zz)},
    {"c_xx", "kg m^2", positiveUpTo(10.0, kInertia), ARM(parameters.inertia_c_xx)},
    {"c_yy", "kg m^2", positiveUpTo(10.0, kInertia), ARM(parameters.inertia_c_yy)},
    {"c_zz", "kg m^2", positiveUpTo(10.0, kInertia), ARM(parameters.inertia_c_zz)},
    {"be_xx", "kg m^2", positiveUpTo(10.0, kInertia), ARM(parameters.inertia_be_xx)},
    {"be_yy", "kg m^2", positiveUpTo(10.0, kInertia), ARM(parameters.inertia_be_yy)},
    {"be_zz", "kg m^2", positiveUpTo(10.0, kInertia), ARM(parameters.inertia_be_zz)},
    {"df_xx", "kg m^2", positiveUpTo(10.0, kInertia), ARM(parameters.inertia_df_xx)},
    {"df_yy", "kg m^2", positiveUpTo(10.0, kInertia), ARM(parameters.inertia_df_yy)},
    {"df_zz", "kg m^2", positiveUpTo(10.0, kInertia), ARM(parameters.inertia_df_zz)},
    {"base_yy", "kg m^2", positiveUpTo(10.0, kInertia), ARM(parameters.inertia_base_yy)},
};

const Field<Arm> kFrictionRows[] = {
    {"viscous_n_m_s_rad", "N m s/rad", closed(0.0, 10.0, kFriction),
     ARM(friction.viscous_n_m_s_rad)},
    {"coulomb_n_m", "N m", closed(0.0, 10.0, kFriction), ARM(friction.coulomb_n_m)},
};

const Field<Arm> kTop[] = {
    {"torque_limits_n_m", "N m", positiveUpTo(100.0, kTorque), ARM(torque_limits.max_abs_n_m)},
    {"plant_model_error_scale", "",
     positiveUpTo(10.0,
                  "the paper's is 0.8; 0 would leave the "
                  "plant without inertia"),
     ARM(plant_model_error_scale)},
    {"min_jacobian_determinant_m3", "m^3",
     positiveUpTo(1.0, "a numerical guard; the Omni's task stays above 2.4e-3 m^3"),
     ARM(parameters.min_jacobian_determinant_m3)},
    {"elbow_relative_range_rad", "rad", symmetric(M_PI, "an angle difference: one half turn"),
     [](Arm& a) {
       return schema::Interval{&a.elbow_relative_min_rad, &a.elbow_relative_max_rad};
     }},
};

#undef ARM

}  // namespace

PhantomOmniArmFile readPhantomOmniArm(const YamlNode& root) {
  PhantomOmniArmFile arm;
  arm.path = root.file();
  schema::readSection(root, kTop, arm, {"kinematics", "dynamics", "friction"});
  schema::readSection(root.child("kinematics"), kKinematics, arm);
  const YamlNode dynamics = root.child("dynamics");
  schema::readSection(dynamics, kDynamics, arm, {"inertia_kg_m2"});
  schema::readSection(dynamics.child("inertia_kg_m2"), kInertias, arm);
  schema::readSection(root.child("friction"), kFrictionRows, arm);
  if (!(arm.elbow_relative_min_rad < arm.elbow_relative_max_rad)) {
    root.fail("elbow_relative_range_rad", "expected [min, max] with min < max");
  }
  return arm;
}

PhantomOmniArmFile loadPhantomOmniArmFile(const std::string& path) {
  return readPhantomOmniArm(YamlNode::loadFile(path));
}

void emitPhantomOmniArm(YAML::Emitter& out, const PhantomOmniArmFile& arm) {
  out << YAML::BeginMap;
  out << YAML::Key << "kinematics" << YAML::Value << YAML::BeginMap;
  schema::emitFields(out, kKinematics, arm);
  out << YAML::EndMap << YAML::Key << "dynamics" << YAML::Value << YAML::BeginMap;
  schema::emitFields(out, kDynamics, arm);
  out << YAML::Key << "inertia_kg_m2" << YAML::Value << YAML::BeginMap;
  schema::emitFields(out, kInertias, arm);
  out << YAML::EndMap << YAML::EndMap;
  out << YAML::Key << "friction" << YAML::Value << YAML::BeginMap;
  schema::emitFields(out, kFrictionRows, arm);
  out << YAML::EndMap;
  schema::emitFields(out, kTop, arm);
  out << YAML::EndMap;
}

std::vector<schema::RowDescription> phantomOmniArmSchema() {
  std::vector<schema::RowDescription> rows;
  for (auto part :
       {schema::describe(kKinematics, "kinematics."), schema::describe(kDynamics, "dynamics."),
        schema::describe(kInertias, "dynamics.inertia_kg_m2."),
        schema::describe(kFrictionRows, "friction."), schema::describe(kTop, "")}) {
    rows.insert(rows.end(), part.begin(), part.end());
  }
  return rows;
}

}  // namespace coop
