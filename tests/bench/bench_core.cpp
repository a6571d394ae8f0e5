// Google Benchmark of the arm model and of one agent's full control step (admittance + load
// distribution + NTSM, task-space dynamics included). Target: under 1 us median per agent step.
// Run with --benchmark_repetitions=N to get medians on a noisy machine.

#include <benchmark/benchmark.h>

#include "../core/agent_fixture.hpp"
#include "coop/core/model/task_space.hpp"

namespace coop {
namespace {

using JV = PhantomOmni::JointVector;

const JV kQ(0.05, 0.3, 0.12);
const JV kQd(0.4, -0.7, 1.1);

const PhantomOmni& arm() {
  static const PhantomOmni a(test::shippedArm().parameters);
  return a;
}

// Results are named before DoNotOptimize: Google Benchmark 1.8 (Debian 13) deprecates passing
// it a temporary.
void BM_Inertia(benchmark::State& state) {
  JV q = kQ;
  for (auto _ : state) {
    benchmark::DoNotOptimize(q);
    auto inertia = arm().inertia(q);
    benchmark::DoNotOptimize(inertia);
  }
}
BENCHMARK(BM_Inertia);

void BM_Coriolis(benchmark::State& state) {
  JV q = kQ, qd = kQd;
  for (auto _ : state) {
    benchmark::DoNotOptimize(q);
    benchmark::DoNotOptimize(qd);
    auto coriolis = arm().coriolis(q, qd);
    benchmark::DoNotOptimize(coriolis);
  }
}
BENCHMARK(BM_Coriolis);

void BM_Gravity(benchmark::State& state) {
  JV q = kQ;
  for (auto _ : state) {
    benchmark::DoNotOptimize(q);
    auto gravity = arm().gravity(q);
    benchmark::DoNotOptimize(gravity);
  }
}
BENCHMARK(BM_Gravity);

void BM_Jacobian(benchmark::State& state) {
  JV q = kQ;
  for (auto _ : state) {
    benchmark::DoNotOptimize(q);
    auto jacobian = arm().jacobian(q);
    benchmark::DoNotOptimize(jacobian);
  }
}
BENCHMARK(BM_Jacobian);

void BM_TaskSpaceDynamics(benchmark::State& state) {
  JV q = kQ, qd = kQd;
  TaskSpaceDynamics<3> dyn;
  for (auto _ : state) {
    benchmark::DoNotOptimize(q);
    auto computed = computeTaskSpaceDynamics<3>(arm(), q, qd, dyn);
    benchmark::DoNotOptimize(computed);
    benchmark::DoNotOptimize(dyn);
  }
}
BENCHMARK(BM_TaskSpaceDynamics);

// range(0): 0 = centralized (agent hears the leader), 1 = decentralized chain (agent 3 hears
// agent 2: II.G reference estimate and II.H load estimate).
void BM_AgentStep(benchmark::State& state) {
  const bool chain = state.range(0) == 1;
  const CommunicationGraph graph = chain ? test::chainGraph() : test::centralizedGraph();
  const std::size_t agent = chain ? 2 : 1;
  AgentController<3> controller(arm(), graph,
                                test::paperAgentConfig(agent, ControlLaw::kAdmittanceNtsm));
  const std::vector<GraspGeometry> grasps = test::paperGrasps();
  const CartesianState object = test::paperObjectAt(0.3);
  controller.reset(graspPointState(object, grasps[agent]));
  controller.setDesiredObject(object);
  for (std::size_t j : graph.neighbours(agent)) {
    controller.setNeighbourReference(j, graspPointState(object, grasps[j]));
    controller.setNeighbourMeasured(j, graspPointState(object, grasps[j]));
  }
  JV q;
  arm().inverseKinematics(Vec3(0.0, 0.05, 0.06), q);
  JV qd = 0.01 * kQd;
  for (auto _ : state) {
    benchmark::DoNotOptimize(q);
    benchmark::DoNotOptimize(qd);
    auto torque = controller.step(q, qd, 1e-3).joint_torque;
    benchmark::DoNotOptimize(torque);
  }
  state.SetLabel(chain ? "decentralized chain" : "centralized");
}
BENCHMARK(BM_AgentStep)->Arg(0)->Arg(1);

}  // namespace
}  // namespace coop

BENCHMARK_MAIN();
