#pragma once
// Distinct, non-zero values for every field of every coop::msg type: the round-trip tests fill
// samples with them so that a field that is not transferred shows up.

#include <cstdint>
#include <cstring>

#include "coop/msg/agent.h"
#include "coop/msg/bounds.h"
#include "coop/msg/geometry.h"
#include "coop/msg/header.h"
#include "coop/msg/object.h"
#include "coop/msg/plant.h"

namespace coop::msg::test {

// Hands out values that differ from each other and from zero in every 32-bit word of their
// encoding, so that a field that is not set, not transferred, or swapped with another field
// shows up both in operator== and in the word-by-word payload check below.
class ValueSource {
 public:
  double real() {
    for (;;) {
      const uint32_t n = next();
      const double sign = (n % 2 == 0) ? 1.0 : -1.0;
      const double v = sign * (n * 1.1 + 1.0 / 3.0);
      uint64_t bits = 0;
      std::memcpy(&bits, &v, sizeof bits);
      if ((bits & 0xFFFFFFFFu) != 0 && (bits >> 32) != 0) {
        return v;
      }
    }
  }
  uint32_t u32() { return 0x00A50000u + next(); }
  int32_t i32() { return -static_cast<int32_t>(0x005A0000 + next()); }
  uint64_t u64() { return 0x0123456700000000ull + 0x10000u + next(); }

 private:
  uint32_t next() { return ++count_; }
  uint32_t count_ = 0;
};

// ---- fill functions, one per type ---------------------------------------------------------

inline void fill(msg::Vector3& v, ValueSource& s) {
  v.x(s.real());
  v.y(s.real());
  v.z(s.real());
}

inline void fill(msg::Point& p, ValueSource& s) {
  p.x(s.real());
  p.y(s.real());
  p.z(s.real());
}

// Not normalised on purpose: the transport must not care, and distinct values catch a
// component order mix-up (x, y, z, w versus w, x, y, z).
inline void fill(msg::Quaternion& q, ValueSource& s) {
  q.x(s.real());
  q.y(s.real());
  q.z(s.real());
  q.w(s.real());
}

inline void fill(msg::Pose& p, ValueSource& s) {
  fill(p.position(), s);
  fill(p.orientation(), s);
}

inline void fill(msg::Twist& t, ValueSource& s) {
  fill(t.linear(), s);
  fill(t.angular(), s);
}

inline void fill(msg::Accel& a, ValueSource& s) {
  fill(a.linear(), s);
  fill(a.angular(), s);
}

inline void fill(msg::Wrench& w, ValueSource& s) {
  fill(w.force(), s);
  fill(w.torque(), s);
}

inline void fill(msg::CartesianState& c, ValueSource& s) {
  fill(c.pose(), s);
  fill(c.twist(), s);
  fill(c.accel(), s);
}

inline void fill(msg::Time& t, ValueSource& s) {
  t.sec(s.i32());
  t.nanosec(s.u32());
}

inline void fill(msg::Header& h, ValueSource& s) {
  h.agent_id(s.u32());
  h.sequence(s.u64());
  fill(h.sim_stamp(), s);
  fill(h.wall_stamp(), s);
  h.frame(msg::FRAME_AGENT_BASE);  // not FRAME_WORLD, which equals the default 0
  h.frame_agent_id(s.u32());
}

// Every array slot is filled, including those past joint_count: they are on the wire too.
inline void fill(msg::JointState& j, ValueSource& s) {
  j.joint_count(msg::MAX_JOINTS - 1);
  for (double& q : j.position()) {
    q = s.real();
  }
  for (double& qd : j.velocity()) {
    qd = s.real();
  }
  for (double& tau : j.effort()) {
    tau = s.real();
  }
}

inline void fill(msg::AgentStateMsg& m, ValueSource& s) {
  fill(m.header(), s);
  fill(m.tip(), s);
  fill(m.joints(), s);
  fill(m.tip_wrench(), s);
  fill(m.object_desired(), s);
  m.object_desired_given(1);
  m.agent_count(msg::MAX_AGENTS - 1);
  for (std::uint32_t& code : m.agent_loss()) {
    code = s.u32();
  }
}

inline void fill(msg::ExternalWrenchMsg& m, ValueSource& s) {
  fill(m.header(), s);
  fill(m.wrench(), s);
}

inline void fill(msg::ReferenceStateMsg& m, ValueSource& s) {
  fill(m.header(), s);
  fill(m.reference(), s);
  fill(m.measured(), s);
}

inline void fill(msg::JointTorqueCommandMsg& m, ValueSource& s) {
  fill(m.header(), s);
  m.joint_count(msg::MAX_JOINTS);
  for (double& tau : m.torque()) {
    tau = s.real();
  }
  m.for_sequence(s.u64());
  m.status(s.u32());
  fill(m.reference_position(), s);
}

inline void fill(msg::ObjectStateMsg& m, ValueSource& s) {
  fill(m.header(), s);
  m.kind(msg::OBJECT_MEASURED);  // not OBJECT_DESIRED, which equals the default 0
  fill(m.object(), s);
  m.agent_count(msg::MAX_AGENTS - 5);
  for (msg::Wrench& w : m.grasp_wrench()) {
    fill(w, s);
  }
  fill(m.internal_force(), s);
  fill(m.external_wrench(), s);
}

inline void fill(msg::AgentPlantStatus& a, ValueSource& s) {
  for (double& tau : a.applied_torque()) {
    tau = s.real();
  }
  a.saturated_joints(s.u32());
  a.command_stale(s.u32());
  fill(a.grasp_force(), s);
  fill(a.internal_force(), s);
  fill(a.tip_position(), s);
  a.command_given(s.u32());
  for (double& tau : a.commanded_torque()) {
    tau = s.real();
  }
  a.command_status(s.u32());
  fill(a.reference_position(), s);
}

inline void fill(msg::PlantStatusMsg& m, ValueSource& s) {
  fill(m.header(), s);
  fill(m.object_desired(), s);
  fill(m.object_actual(), s);
  fill(m.external_force(), s);
  m.force_active(s.u32());
  m.constraint_violation_m(s.real());
  m.agent_count(msg::MAX_AGENTS - 2);
  for (msg::AgentPlantStatus& a : m.agents()) {
    fill(a, s);
  }
}

inline void fill(msg::RecorderProgressMsg& m, ValueSource& s) {
  fill(m.header(), s);
  m.scenario_digest(s.u64());
}

}  // namespace coop::msg::test
