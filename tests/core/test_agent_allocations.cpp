// One agent's control step allocates nothing on the heap: every global operator new in this
// binary is counted, and 10,000 steps of each configuration must add zero.

#include <gtest/gtest.h>

#include <atomic>
#include <cstdlib>
#include <new>

#include "agent_fixture.hpp"
#include "coop/core/run/closed_loop.hpp"
#include "redundant_arm_kind.hpp"

namespace {
std::atomic<long> g_allocations{0};
}  // namespace

// The replaced operators below pair malloc with free; inlined into a standard container, GCC
// sees the free without the malloc behind `new` and warns of a mismatch that is not there.
#if defined(__GNUC__) && !defined(__clang__)
#pragma GCC diagnostic ignored "-Wmismatched-new-delete"
#endif

void* operator new(std::size_t size) {
  g_allocations.fetch_add(1, std::memory_order_relaxed);
  if (void* p = std::malloc(size == 0 ? 1 : size)) {
    return p;
  }
  throw std::bad_alloc();
}
void* operator new[](std::size_t size) {
  return operator new(size);
}
void operator delete(void* p) noexcept {
  std::free(p);
}
void operator delete[](void* p) noexcept {
  std::free(p);
}
void operator delete(void* p, std::size_t) noexcept {
  std::free(p);
}
void operator delete[](void* p, std::size_t) noexcept {
  std::free(p);
}

namespace coop {
namespace {

using JV = PhantomOmni::JointVector;

long allocationsDuringSteps(const CommunicationGraph& graph, std::size_t agent, ControlLaw law,
                            bool agent_2_lost = false) {
  const PhantomOmni arm(test::shippedArm().parameters);
  AgentController<3> controller(arm, graph, test::paperAgentConfig(agent, law));
  controller.reset(graspPointState(test::paperObjectAt(0.0), test::paperGrasps()[agent]));
  if (agent_2_lost) {
    // The survivors' pseudo-inverse and the link rule (docs/faults_model.md).
    EXPECT_TRUE(controller.markAgentLost(1, {}));
  }
  JV q;
  EXPECT_TRUE(arm.inverseKinematics(Vec3(0.0, 0.05, 0.06), q));
  const std::vector<GraspGeometry> grasps = test::paperGrasps();
  const long before = g_allocations.load();
  double checksum = 0.0;
  for (int k = 0; k < 10000; ++k) {
    const double t = k * 1e-3;
    const CartesianState object = test::paperObjectAt(t);
    controller.setDesiredObject(object);
    for (std::size_t j : graph.neighbours(agent)) {
      const CartesianState grasp = graspPointState(object, grasps[j]);
      controller.setNeighbourReference(j, grasp);
      controller.setNeighbourMeasured(j, grasp);
    }
    Wrench h = Wrench::Zero();
    h(1) = 0.3 * std::sin(t);
    controller.setExternalWrench(h);
    const JV qd(0.01 * std::sin(t), 0.02, -0.01);
    checksum += controller.step(q + 0.01 * qd, qd, 1e-3).joint_torque.sum();
  }
  const long allocations = g_allocations.load() - before;
  EXPECT_TRUE(std::isfinite(checksum));
  return allocations;
}

TEST(AgentStep, AllocatesNothing) {
  // The counter itself must see allocations, or a zero below would prove nothing.
  // A call of operator new itself, which, unlike a new-expression, the compiler may not elide.
  const long probe = g_allocations.load();
  void* volatile raw = ::operator new(64);
  ::operator delete(raw);
  ASSERT_EQ(g_allocations.load() - probe, 1);

  EXPECT_EQ(allocationsDuringSteps(test::centralizedGraph(), 1, ControlLaw::kAdmittanceNtsm), 0);
  EXPECT_EQ(allocationsDuringSteps(test::centralizedGraph(), 2, ControlLaw::kImpedance), 0);
  EXPECT_EQ(allocationsDuringSteps(test::chainGraph(), 2, ControlLaw::kAdmittanceNtsm), 0);
  EXPECT_EQ(allocationsDuringSteps(test::centralizedGraph(), 0, ControlLaw::kAdmittanceNtsm, true),
            0);
  EXPECT_EQ(allocationsDuringSteps(test::chainGraph(), 2, ControlLaw::kAdmittanceNtsm, true), 0);
}

// A period of the whole loop, the plant side and every agent side through the arm kind's
// ArmPlant and ArmController, allocates nothing either: for the Omni and for a four-joint kind.
long allocationsDuringLoopSteps(const Scenario& s) {
  ClosedLoop loop(s);
  loop.step();  // the first step may size what it keeps
  const long before = g_allocations.load();
  for (int k = 0; k < 2000 && !loop.done(); ++k) {
    loop.step();
  }
  return g_allocations.load() - before;
}

TEST(LoopStep, AllocatesNothingForAnyArmKind) {
  EXPECT_EQ(
      allocationsDuringLoopSteps(loadScenario(test::sourcePath("scenarios/centralized.yaml"), {})),
      0);
  EXPECT_EQ(allocationsDuringLoopSteps(
                loadScenario(test::sourcePath("scenarios/decentralized.yaml"), {})),
            0);
  EXPECT_EQ(allocationsDuringLoopSteps(
                test::centralizedOnArmKind("redundant_test", COOP_TEST_TMP_DIR, {})),
            0);
}

}  // namespace
}  // namespace coop
