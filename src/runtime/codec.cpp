#include "coop/runtime/codec.hpp"

#include <time.h>

#include <algorithm>
#include <cmath>

namespace coop::runtime::codec {

// A scenario that loads is one the wire carries.
static_assert(msg::MAX_AGENTS == kMaxAgents, "idl/bounds.idl MAX_AGENTS and coop::kMaxAgents");

namespace {

static_assert(msg::MAX_JOINTS == kMaxJoints, "idl/bounds.idl MAX_JOINTS and coop::kMaxJoints");

Decoded worst(Decoded a, Decoded b) noexcept {
  return a == Decoded::kMalformed || b == Decoded::kMalformed   ? Decoded::kMalformed
         : a == Decoded::kNonFinite || b == Decoded::kNonFinite ? Decoded::kNonFinite
                                                                : Decoded::kOk;
}
Decoded finite(bool ok) noexcept {
  return ok ? Decoded::kOk : Decoded::kNonFinite;
}
// The header's own fields: a frame kind that exists, nanoseconds below a second.
Decoded checkHeader(const msg::Header& h) noexcept {
  return h.frame() <= msg::FRAME_OBJECT && h.wall_stamp().nanosec() < 1000000000u &&
                 h.sim_stamp().nanosec() < 1000000000u
             ? Decoded::kOk
             : Decoded::kMalformed;
}

}  // namespace

const char* describe(Decoded d) noexcept {
  switch (d) {
    case Decoded::kOk:
      return "valid";
    case Decoded::kNonFinite:
      return "a non-finite or malformed sample on the wire (a number that is not finite)";
    case Decoded::kMalformed:
      return "a non-finite or malformed sample on the wire (a count or kind out of range)";
    case Decoded::kOutOfRange:
      return "a sample on the wire that is not of this run (a step beyond it, or another agent's "
             "id)";
  }
  return "unknown";
}

WireStatus toWire(AgentStepStatus s) noexcept {
  switch (s) {
    case AgentStepStatus::kSingular:
      return WireStatus::kSingular;
    case AgentStepStatus::kStale:
      return WireStatus::kStale;
    case AgentStepStatus::kOk:
      break;
  }
  return WireStatus::kOk;
}
AgentStepStatus fromWire(WireStatus s) noexcept {
  switch (s) {
    case WireStatus::kSingular:
      return AgentStepStatus::kSingular;
    case WireStatus::kStale:
      return AgentStepStatus::kStale;
    case WireStatus::kOk:
      break;
  }
  return AgentStepStatus::kOk;
}

void encode(const Vec3& v, msg::Vector3& m) noexcept {
  m.x(v.x());
  m.y(v.y());
  m.z(v.z());
}
Vec3 decode(const msg::Vector3& m) noexcept {
  return {m.x(), m.y(), m.z()};
}

void encode(const CartesianState& s, msg::CartesianState& m) noexcept {
  m.pose().position().x(s.position.x());
  m.pose().position().y(s.position.y());
  m.pose().position().z(s.position.z());
  m.pose().orientation().x(s.orientation.x());
  m.pose().orientation().y(s.orientation.y());
  m.pose().orientation().z(s.orientation.z());
  m.pose().orientation().w(s.orientation.w());
  encode(s.linear_velocity, m.twist().linear());
  encode(s.angular_velocity, m.twist().angular());
  encode(s.linear_acceleration, m.accel().linear());
  encode(s.angular_acceleration, m.accel().angular());
}
CartesianState decode(const msg::CartesianState& m) noexcept {
  CartesianState s;
  const msg::Point& p = m.pose().position();
  s.position = Vec3(p.x(), p.y(), p.z());
  const msg::Quaternion& q = m.pose().orientation();
  s.orientation = Quat(q.w(), q.x(), q.y(), q.z());
  s.linear_velocity = decode(m.twist().linear());
  s.angular_velocity = decode(m.twist().angular());
  s.linear_acceleration = decode(m.accel().linear());
  s.angular_acceleration = decode(m.accel().angular());
  return s;
}

void encode(const Wrench& h, msg::Wrench& m) noexcept {
  encode(Vec3(h.head<3>()), m.force());
  encode(Vec3(h.tail<3>()), m.torque());
}
Wrench decode(const msg::Wrench& m) noexcept {
  Wrench h;
  h << decode(m.force()), decode(m.torque());
  return h;
}

void encode(double seconds, msg::Time& m) noexcept {
  const double whole = std::floor(seconds);
  m.sec(static_cast<int32_t>(whole));
  m.nanosec(static_cast<uint32_t>(std::llround((seconds - whole) * 1e9) % 1000000000));
}
double decode(const msg::Time& m) noexcept {
  return m.sec() + 1e-9 * m.nanosec();
}

bool isFinite(const CartesianState& s) noexcept {
  return s.position.allFinite() && s.orientation.coeffs().allFinite() &&
         s.linear_velocity.allFinite() && s.angular_velocity.allFinite() &&
         s.linear_acceleration.allFinite() && s.angular_acceleration.allFinite() &&
         std::abs(s.orientation.norm() - 1.0) < 1e-6;
}

void stamp(msg::Header& h, std::size_t agent_id, std::uint64_t step, double sim_time_s,
           msg::FrameKind frame) noexcept {
  h.agent_id(static_cast<uint32_t>(agent_id));
  h.sequence(step);
  encode(sim_time_s, h.sim_stamp());
  timespec now{};
  clock_gettime(CLOCK_REALTIME, &now);
  h.wall_stamp().sec(static_cast<int32_t>(now.tv_sec));
  h.wall_stamp().nanosec(static_cast<uint32_t>(now.tv_nsec));
  h.frame(frame);
  h.frame_agent_id(0);
}

double ageUs(const msg::Header& h) noexcept {
  timespec now{};
  clock_gettime(CLOCK_REALTIME, &now);
  return 1e6 * (static_cast<double>(now.tv_sec - h.wall_stamp().sec()) +
                1e-9 * (static_cast<double>(now.tv_nsec) -
                        static_cast<double>(h.wall_stamp().nanosec())));
}

// The joint count a destination takes: its own length once its owner has sized it to the run's
// arm, so a sample of another arm is malformed; an unsized one takes the sample's, within the
// wire's bound.
bool jointCountFits(std::uint32_t wire, Eigen::Index destination) noexcept {
  return destination > 0 ? wire == static_cast<std::uint32_t>(destination)
                         : wire >= 1 && wire <= msg::MAX_JOINTS;
}

Decoded checkOrigin(const msg::Header& h, std::size_t agent_id, std::uint64_t steps) noexcept {
  return h.agent_id() == agent_id && h.sequence() < steps ? Decoded::kOk : Decoded::kOutOfRange;
}

void encodeState(const AgentMeasurement& m, const JointValues& applied_torque,
                 const Wrench& tip_wrench, const CartesianState* desired_object,
                 const TeamLoss& team, msg::AgentStateMsg& out) noexcept {
  encode(tip_wrench, out.tip_wrench());
  out.object_desired_given(desired_object != nullptr ? 1 : 0);
  encode(desired_object != nullptr ? *desired_object : CartesianState{}, out.object_desired());
  out.agent_count(team.count);
  for (std::size_t j = 0; j < team.code.size(); ++j) {
    out.agent_loss()[j] = j < team.count ? team.code[j] : 0;
  }
  encode(m.tip, out.tip());
  const Eigen::Index joints = m.q_rad.size();
  out.joints().joint_count(static_cast<std::uint32_t>(joints));
  for (Eigen::Index j = 0; j < joints; ++j) {
    const auto jj = static_cast<std::size_t>(j);
    out.joints().position()[jj] = m.q_rad(j);
    out.joints().velocity()[jj] = m.qdot_rad_s(j);
    out.joints().effort()[jj] = applied_torque(j);
  }
}
Decoded decodeState(const msg::AgentStateMsg& in, AgentInputs& in_values) noexcept {
  in_values.wrench = decode(in.tip_wrench());
  if (in.object_desired_given() > 1) {
    return Decoded::kMalformed;
  }
  in_values.desired_given = in.object_desired_given() == 1;
  bool desired_finite = true;
  if (in_values.desired_given) {
    in_values.desired_object = decode(in.object_desired());
    desired_finite = isFinite(in_values.desired_object);
  }
  return worst(decodeMeasurement(in, in_values.measurement),
               finite(in_values.wrench.allFinite() && desired_finite));
}

Decoded decodeMeasurement(const msg::AgentStateMsg& in, AgentMeasurement& m) noexcept {
  const std::uint32_t joints = in.joints().joint_count();
  if (!jointCountFits(joints, m.q_rad.size()) || in.agent_count() > msg::MAX_AGENTS) {
    return Decoded::kMalformed;
  }
  for (std::size_t j = 0; j < in.agent_count(); ++j) {
    if (in.agent_loss()[j] >= kLossCodes) {
      return Decoded::kMalformed;
    }
  }
  m.q_rad.resize(joints);
  m.qdot_rad_s.resize(joints);
  for (std::size_t j = 0; j < joints; ++j) {
    m.q_rad(static_cast<int>(j)) = in.joints().position()[j];
    m.qdot_rad_s(static_cast<int>(j)) = in.joints().velocity()[j];
  }
  m.tip = decode(in.tip());
  return worst(checkHeader(in.header()),
               finite(isFinite(m.tip) && m.q_rad.allFinite() && m.qdot_rad_s.allFinite()));
}

void decodeTeamLoss(const msg::AgentStateMsg& in, TeamLoss& team) noexcept {
  team.count = std::min<std::uint32_t>(in.agent_count(), msg::MAX_AGENTS);
  for (std::size_t j = 0; j < team.count; ++j) {
    team.code[j] = in.agent_loss()[j];
  }
}

void encodeWrench(const Wrench& h, msg::ExternalWrenchMsg& out) noexcept {
  encode(h, out.wrench());
}
Decoded decodeWrench(const msg::ExternalWrenchMsg& in, Wrench& h) noexcept {
  h = decode(in.wrench());
  return worst(checkHeader(in.header()), finite(h.allFinite()));
}

void encodeObject(const CartesianState& s, msg::ObjectStateKind kind,
                  msg::ObjectStateMsg& out) noexcept {
  out.kind(static_cast<uint32_t>(kind));
  encode(s, out.object());
}
Decoded decodeObject(const msg::ObjectStateMsg& in, CartesianState& s) noexcept {
  if (in.kind() > msg::OBJECT_MEASURED || in.agent_count() > msg::MAX_AGENTS) {
    return Decoded::kMalformed;
  }
  s = decode(in.object());
  return worst(checkHeader(in.header()), finite(isFinite(s)));
}

void encodeReference(const NeighbourSample& s, msg::ReferenceStateMsg& out) noexcept {
  encode(s.reference, out.reference());
  encode(s.measured, out.measured());
}
Decoded decodeReference(const msg::ReferenceStateMsg& in, NeighbourSample& s) noexcept {
  s.reference = decode(in.reference());
  s.measured = decode(in.measured());
  return worst(checkHeader(in.header()), finite(isFinite(s.reference) && isFinite(s.measured)));
}

void encodeCommand(const Command& c, std::size_t agent, msg::JointTorqueCommandMsg& out) noexcept {
  out.header().frame_agent_id(static_cast<uint32_t>(agent));
  out.joint_count(static_cast<std::uint32_t>(c.torque.size()));
  for (Eigen::Index j = 0; j < c.torque.size(); ++j) {
    out.torque()[static_cast<std::size_t>(j)] = c.torque(j);
  }
  out.for_sequence(c.for_step);
  out.status(static_cast<std::uint32_t>(toWire(c.status)));
  encode(c.reference_position, out.reference_position());
}
Decoded decodeCommand(const msg::JointTorqueCommandMsg& in, Command& c) noexcept {
  const std::uint32_t joints = in.joint_count();
  if (!jointCountFits(joints, c.torque.size()) ||
      in.status() > static_cast<std::uint32_t>(WireStatus::kStale)) {
    return Decoded::kMalformed;
  }
  c.torque.resize(joints);
  for (std::size_t j = 0; j < joints; ++j) {
    c.torque(static_cast<int>(j)) = in.torque()[j];
  }
  c.for_step = in.for_sequence();
  c.status = fromWire(static_cast<WireStatus>(in.status()));
  c.reference_position = decode(in.reference_position());
  return worst(checkHeader(in.header()),
               finite(c.torque.allFinite() && c.reference_position.allFinite()));
}

AgentInputs inputsFor(int joints) {
  AgentInputs in;
  in.measurement.q_rad.setZero(joints);
  in.measurement.qdot_rad_s.setZero(joints);
  in.measurement.qddot_rad_s2.setZero(joints);
  return in;
}

Command commandFor(int joints) {
  Command c;
  c.torque.setZero(joints);
  return c;
}

void encodePlantStatus(const PlantStatus& p, msg::PlantStatusMsg& out) noexcept {
  const StepRecord& r = p.record;
  const std::vector<std::uint8_t>& stale = p.stale;
  encode(r.object_desired, out.object_desired());
  encode(r.object_actual, out.object_actual());
  encode(r.external_force, out.external_force());
  out.force_active(r.force_active ? 1 : 0);
  out.constraint_violation_m(r.constraint_violation_m);
  out.agent_count(static_cast<uint32_t>(r.agents.size()));
  for (std::size_t i = 0; i < r.agents.size(); ++i) {
    msg::AgentPlantStatus& a = out.agents()[i];
    const JointValues& applied = r.agents[i].torque_applied;
    for (Eigen::Index j = 0; j < applied.size(); ++j) {
      a.applied_torque()[static_cast<std::size_t>(j)] = applied(j);
    }
    a.saturated_joints(static_cast<uint32_t>(r.agents[i].saturated_joints));
    a.command_stale(stale[i]);
    encode(r.agents[i].grasp_force, a.grasp_force());
    encode(r.agents[i].internal_force, a.internal_force());
    encode(r.agents[i].actual, a.tip_position());
    a.command_given(p.command_given[i]);
    const JointValues& commanded = r.agents[i].torque_commanded;
    for (Eigen::Index j = 0; j < commanded.size(); ++j) {
      a.commanded_torque()[static_cast<std::size_t>(j)] = commanded(j);
    }
    a.command_status(static_cast<std::uint32_t>(toWire(r.agents[i].status)));
    encode(r.agents[i].reference.position, a.reference_position());
  }
}

Decoded decodePlantStatus(const msg::PlantStatusMsg& in, PlantStatus& status) noexcept {
  StepRecord& r = status.record;
  std::vector<std::uint8_t>& stale = status.stale;
  if (in.agent_count() != r.agents.size() || in.force_active() > 1) {
    return Decoded::kMalformed;
  }
  r.object_desired = decode(in.object_desired());
  r.object_actual = decode(in.object_actual());
  r.external_force = decode(in.external_force());
  r.force_active = in.force_active() != 0;
  r.constraint_violation_m = in.constraint_violation_m();
  bool ok = isFinite(r.object_desired) && isFinite(r.object_actual) &&
            r.external_force.allFinite() && std::isfinite(r.constraint_violation_m);
  bool kinds_ok = true;
  for (std::size_t i = 0; i < r.agents.size(); ++i) {
    const msg::AgentPlantStatus& p = in.agents()[i];
    AgentRecord& a = r.agents[i];
    // The status carries no joint count: the record's, which its owner sized (PlantStatus).
    const auto joints = static_cast<std::size_t>(a.torque_applied.size());
    for (std::size_t j = 0; j < joints; ++j) {
      a.torque_applied(static_cast<int>(j)) = p.applied_torque()[j];
    }
    a.saturated_joints = static_cast<int>(p.saturated_joints());
    a.grasp_force = decode(p.grasp_force());
    a.internal_force = decode(p.internal_force());
    a.actual = decode(p.tip_position());
    stale[i] = p.command_stale() != 0 ? 1 : 0;
    status.command_given[i] = p.command_given() != 0 ? 1 : 0;
    a.torque_commanded.resize(static_cast<Eigen::Index>(joints));
    for (std::size_t j = 0; j < joints; ++j) {
      a.torque_commanded(static_cast<int>(j)) = p.commanded_torque()[j];
    }
    a.status = fromWire(static_cast<WireStatus>(
        std::min(p.command_status(), static_cast<std::uint32_t>(WireStatus::kStale))));
    a.reference.position = decode(p.reference_position());
    ok = ok && a.torque_applied.allFinite() && a.grasp_force.allFinite() &&
         a.internal_force.allFinite() && a.actual.allFinite() && p.saturated_joints() <= joints &&
         a.torque_commanded.allFinite() && a.reference.position.allFinite();
    kinds_ok = kinds_ok && p.command_given() <= 1 &&
               p.command_status() <= static_cast<std::uint32_t>(WireStatus::kStale);
  }
  if (!kinds_ok) {
    return Decoded::kMalformed;
  }
  return worst(checkHeader(in.header()), finite(ok));
}

}  // namespace coop::runtime::codec
