#include "coop/core/scenario/arm_kind.hpp"

#include <array>
#include <cmath>
#include <sstream>
#include <stdexcept>

#include "coop/core/model/phantom_omni.hpp"
#include "coop/core/model/task_space.hpp"
#include "coop/core/scenario/arm_kind.hxx"

namespace coop {
namespace {

// The Phantom Omni: its constants, friction, limits, stops and model error from the arm file.
std::string omniWorkspaceProblem(const Scenario& s, std::size_t /*agent*/, const Vec3& point) {
  const PhantomOmni arm(s.arm.parameters);
  Vec3 q = Vec3::Zero();
  if (!arm.inverseKinematics(point, q)) {
    return "out of reach";
  }
  const double elbow = q(2) - q(1);
  if (elbow < s.arm.elbow_relative_min_rad || elbow > s.arm.elbow_relative_max_rad) {
    std::ostringstream m;
    m << "needing an elbow angle q3 - q2 = " << elbow << " rad beyond the stops";
    return m.str();
  }
  // A margin over the controller's own threshold, so that the run starts well clear of it.
  if (!(jacobianMeasure<3, 3>(arm.jacobian(q)) >= 100 * arm.minJacobianDeterminant())) {
    return "too close to a singular pose";
  }
  return "";
}

std::unique_ptr<ArmPlant> omniPlant(const Scenario& s) {
  const double scale = s.plant_model_error ? s.arm.plant_model_error_scale : 1.0;
  return std::make_unique<ArmPlantOf<PhantomOmni>>(
      PhantomOmni(s.arm.parameters, scale), PhantomOmni(s.arm.parameters),
      plantConfigFor<3>(s, s.arm.friction, s.arm.torque_limits));
}

std::unique_ptr<ArmController> omniController(const Scenario& s, const CommunicationGraph& graph,
                                              std::size_t agent) {
  return std::make_unique<ArmControllerOf<PhantomOmni>>(PhantomOmni(s.arm.parameters), graph,
                                                        agentControllerConfig(s, agent));
}

constexpr std::size_t kMaxArmKinds = 8;

struct Registry {
  std::vector<ArmKind> kinds;
  std::array<const char*, kMaxArmKinds + 1> names{};  // nullptr-terminated, never reallocated

  Registry() {
    add({"phantom_omni", "the Phantom Omni of the paper (3 joints), from the scenario's arm_file",
         PhantomOmni::kDof, omniWorkspaceProblem, omniPlant, omniController});
  }
  void add(const ArmKind& kind) {
    if (kinds.size() == kMaxArmKinds) {
      throw std::invalid_argument("arm kinds: the table holds " + std::to_string(kMaxArmKinds));
    }
    names[kinds.size()] = kind.name;
    kinds.push_back(kind);
  }
};

Registry& registry() {
  static Registry r;
  return r;
}

}  // namespace

const std::vector<ArmKind>& armKinds() {
  return registry().kinds;
}

const ArmKind* findArmKind(const std::string& name) noexcept {
  for (const ArmKind& k : registry().kinds) {
    if (name == k.name) {
      return &k;
    }
  }
  return nullptr;
}

const char* const* armKindNames() noexcept {
  return registry().names.data();
}

void registerArmKind(const ArmKind& kind) {
  if (findArmKind(kind.name) != nullptr) {
    throw std::invalid_argument(std::string("arm kind '") + kind.name + "' is already declared");
  }
  if (kind.joint_count < 3 || kind.joint_count > kMaxJoints) {
    throw std::invalid_argument(std::string("arm kind '") + kind.name +
                                "': " + std::to_string(kind.joint_count) + " joints, not in [3, " +
                                std::to_string(kMaxJoints) + "]");
  }
  registry().add(kind);
}

}  // namespace coop
