// The codec between the IDL types and the core's: every field survives a round trip, and what
// the wire can carry but the core must not see is refused with its reason. No DDS here.

#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "coop/runtime/codec.hpp"

namespace coop::runtime::codec {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

CartesianState someState(double seed) {
  CartesianState s;
  s.position = Vec3(0.01 * seed, -0.02, 0.06);
  s.orientation = Quat(Eigen::AngleAxisd(0.3 * seed, Vec3(0.0, 0.6, 0.8)));
  s.linear_velocity = Vec3(1.0, 2.0, 3.0) * seed;
  s.angular_velocity = Vec3(-1.0, 0.5, 0.25);
  s.linear_acceleration = Vec3(0.1, 0.2, 0.3);
  s.angular_acceleration = Vec3(-0.3, -0.2, -0.1);
  return s;
}

void expectSame(const CartesianState& a, const CartesianState& b) {
  EXPECT_EQ(a.position, b.position);
  EXPECT_EQ(a.orientation.coeffs(), b.orientation.coeffs());
  EXPECT_EQ(a.linear_velocity, b.linear_velocity);
  EXPECT_EQ(a.angular_velocity, b.angular_velocity);
  EXPECT_EQ(a.linear_acceleration, b.linear_acceleration);
  EXPECT_EQ(a.angular_acceleration, b.angular_acceleration);
}

// A three-joint arm at rest, as the run's arm is: every joint vector of a run has its length.
AgentMeasurement atRest() {
  AgentMeasurement m;
  m.q_rad.setZero(3);
  m.qdot_rad_s.setZero(3);
  m.qddot_rad_s2.setZero(3);
  return m;
}

TEST(Codec, AStateSurvivesTheWireBitForBit) {
  AgentMeasurement m;
  m.q_rad = Vec3(0.1, -0.7, 1.3);
  m.qdot_rad_s = Vec3(0.01, 0.02, -0.03);
  m.tip = someState(1.0);
  TeamLoss team;
  team.count = 3;
  team.code = {0, 2, 3};
  msg::AgentStateMsg wire;
  const CartesianState desired = someState(3.0);
  encodeState(m, Vec3(0.1, 0.2, 0.3), Wrench::Ones(), &desired, team, wire);
  AgentInputs inputs;
  ASSERT_EQ(decodeState(wire, inputs), Decoded::kOk);
  EXPECT_TRUE(inputs.desired_given);
  expectSame(inputs.desired_object, desired);
  const AgentMeasurement& back = inputs.measurement;
  EXPECT_EQ(back.q_rad, m.q_rad);
  EXPECT_EQ(back.qdot_rad_s, m.qdot_rad_s);
  expectSame(back.tip, m.tip);
  EXPECT_EQ(inputs.wrench, Wrench::Ones());
  EXPECT_EQ(wire.joints().effort()[2], 0.3);
  TeamLoss heard;
  decodeTeamLoss(wire, heard);
  EXPECT_EQ(heard.count, 3u);
  EXPECT_EQ(heard.code, team.code);
}

TEST(Codec, AStateWithATeamPastTheBoundOrAnUnknownLossCodeIsMalformed) {
  TeamLoss team;
  team.count = 2;
  msg::AgentStateMsg wire;
  encodeState(atRest(), Vec3::Zero(), Wrench::Zero(), nullptr, team, wire);
  AgentMeasurement m;
  m.tip.orientation = Quat::Identity();
  wire.agent_loss()[1] = kLossCodes;
  EXPECT_EQ(decodeMeasurement(wire, m), Decoded::kMalformed);
  wire.agent_loss()[1] = 0;
  wire.agent_count(msg::MAX_AGENTS + 1);
  EXPECT_EQ(decodeMeasurement(wire, m), Decoded::kMalformed);
}

TEST(Codec, AStateForAnAgentOffTheLeaderCarriesNoDesiredObjectAndAnUnknownFlagIsMalformed) {
  TeamLoss team;
  team.count = 1;
  msg::AgentStateMsg wire;
  const AgentMeasurement m = atRest();
  encodeState(m, Vec3::Zero(), Wrench::Zero(), nullptr, team, wire);
  AgentInputs inputs;
  inputs.desired_object = someState(4.0);
  ASSERT_EQ(decodeState(wire, inputs), Decoded::kOk);
  EXPECT_FALSE(inputs.desired_given);
  wire.object_desired_given(2);
  EXPECT_EQ(decodeState(wire, inputs), Decoded::kMalformed);
  const CartesianState desired = someState(5.0);
  encodeState(m, Vec3::Zero(), Wrench::Zero(), &desired, team, wire);
  wire.object_desired().twist().linear().y(std::nan(""));
  EXPECT_EQ(decodeState(wire, inputs), Decoded::kNonFinite);
}

TEST(Codec, QuaternionsChangeOrderOnlyOnTheWire) {
  msg::CartesianState wire;
  CartesianState s = someState(2.0);
  encode(s, wire);
  EXPECT_EQ(wire.pose().orientation().w(), s.orientation.w());
  EXPECT_EQ(wire.pose().orientation().x(), s.orientation.x());
  expectSame(decode(wire), s);
}

TEST(Codec, ACommandKeepsItsStepAndItsStatusStaleIsItsOwn) {
  for (AgentStepStatus status :
       {AgentStepStatus::kOk, AgentStepStatus::kSingular, AgentStepStatus::kStale}) {
    msg::JointTorqueCommandMsg wire;
    encodeCommand({Vec3(0.1, -0.2, 0.3), 1234, status}, 1, wire);
    Command back;
    ASSERT_EQ(decodeCommand(wire, back), Decoded::kOk);
    EXPECT_EQ(back.torque, Vec3(0.1, -0.2, 0.3));
    EXPECT_EQ(back.for_step, 1234u);
    EXPECT_EQ(back.status, status);
  }
  msg::JointTorqueCommandMsg stale;
  encodeCommand({Vec3::Zero(), 0, AgentStepStatus::kStale}, 0, stale);
  EXPECT_EQ(stale.status(), 2u) << "stale is not singular (1) on the wire";
}

TEST(Codec, RefusesNonFiniteNumbers) {
  msg::AgentStateMsg state;
  encodeState(atRest(), Vec3::Zero(), Wrench::Zero(), nullptr, TeamLoss{}, state);
  state.tip().pose().orientation().w(1.0);
  state.joints().velocity()[1] = kNaN;
  AgentMeasurement m;
  EXPECT_EQ(decodeMeasurement(state, m), Decoded::kNonFinite);

  msg::JointTorqueCommandMsg command;
  encodeCommand({Vec3(0.0, std::numeric_limits<double>::infinity(), 0.0), 0, AgentStepStatus::kOk},
                0, command);
  Command c;
  EXPECT_EQ(decodeCommand(command, c), Decoded::kNonFinite);

  msg::ReferenceStateMsg reference;
  NeighbourSample sample{someState(1.0), someState(2.0)};
  sample.measured.orientation = Quat(2.0, 0.0, 0.0, 0.0);  // not of unit length
  encodeReference(sample, reference);
  NeighbourSample back;
  EXPECT_EQ(decodeReference(reference, back), Decoded::kNonFinite);

  msg::ExternalWrenchMsg wrench;
  Wrench h = Wrench::Zero();
  h(4) = kNaN;
  encodeWrench(h, wrench);
  Wrench hb;
  EXPECT_EQ(decodeWrench(wrench, hb), Decoded::kNonFinite);
}

TEST(Codec, RefusesCountsAndKindsOutOfRange) {
  msg::AgentStateMsg state;
  encodeState(atRest(), Vec3::Zero(), Wrench::Zero(), nullptr, TeamLoss{}, state);
  state.tip().pose().orientation().w(1.0);
  state.joints().joint_count(7);  // the IDL allows 7; the run's arm has 3
  AgentMeasurement m = atRest();
  EXPECT_EQ(decodeMeasurement(state, m), Decoded::kMalformed);
  state.joints().joint_count(msg::MAX_JOINTS + 1);
  AgentMeasurement unsized;
  EXPECT_EQ(decodeMeasurement(state, unsized), Decoded::kMalformed) << "past the wire's bound";
  state.joints().joint_count(4);
  ASSERT_EQ(decodeMeasurement(state, unsized), Decoded::kOk) << "an unsized one takes the sample's";
  EXPECT_EQ(unsized.q_rad.size(), 4);

  msg::JointTorqueCommandMsg four_joints;
  encodeCommand({Eigen::Vector4d(0.1, 0.2, 0.3, 0.4), 0, AgentStepStatus::kOk}, 0, four_joints);
  Command three = commandFor(3);
  EXPECT_EQ(decodeCommand(four_joints, three), Decoded::kMalformed) << "another arm kind's";

  msg::JointTorqueCommandMsg command;
  encodeCommand({Vec3::Zero(), 0, AgentStepStatus::kOk}, 0, command);
  command.status(3);
  Command c;
  EXPECT_EQ(decodeCommand(command, c), Decoded::kMalformed);
  command.status(0);
  command.header().frame(7);
  EXPECT_EQ(decodeCommand(command, c), Decoded::kMalformed);

  msg::ObjectStateMsg object;
  encodeObject(someState(1.0), msg::OBJECT_DESIRED, object);
  object.kind(9);
  CartesianState s;
  EXPECT_EQ(decodeObject(object, s), Decoded::kMalformed);
}

TEST(Codec, APlantStatusCarriesThePlantsPartOfTheRecord) {
  PlantStatus sent(3, 3);
  sent.record.object_desired = someState(1.0);
  sent.record.object_actual = someState(1.5);
  sent.record.external_force = Vec3(0.0, 1.0, 0.0);
  sent.record.force_active = true;
  sent.record.constraint_violation_m = 1e-9;
  sent.record.agents[2].torque_applied = Vec3(0.1, 0.2, 0.3);
  sent.record.agents[2].saturated_joints = 1;
  sent.record.agents[1].internal_force = Vec3(-0.5, 0.0, 0.5);
  sent.stale = {0, 1, 0};
  msg::PlantStatusMsg wire;
  encodePlantStatus(sent, wire);
  PlantStatus back(3, 3);
  ASSERT_EQ(decodePlantStatus(wire, back), Decoded::kOk);
  expectSame(back.record.object_actual, sent.record.object_actual);
  EXPECT_TRUE(back.record.force_active);
  EXPECT_EQ(back.record.agents[2].torque_applied, sent.record.agents[2].torque_applied);
  EXPECT_EQ(back.record.agents[2].saturated_joints, 1);
  EXPECT_EQ(back.record.agents[1].internal_force, sent.record.agents[1].internal_force);
  EXPECT_EQ(back.stale, sent.stale);
  PlantStatus four(4, 3);
  EXPECT_EQ(decodePlantStatus(wire, four), Decoded::kMalformed) << "another run's agent count";
}

}  // namespace
}  // namespace coop::runtime::codec
