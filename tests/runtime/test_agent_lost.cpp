// An agent lost mid-carry over DDS in real time (docs/faults_model.md, section 7): four arms,
// agent 2's process killed; the others carry on, it lets go or holds, and restarted with
// --rejoin it takes its share back without a torque step.

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "node_run.hpp"

namespace coop {
namespace {

using namespace fault_test;  // the shared run helpers (node_run.hpp)

// ---- an agent lost mid-carry (docs/faults_model.md) ----------------------------------------

// A run's timeseries.csv: its column names and its complete rows.
struct TimeSeries {
  std::vector<std::string> names;
  std::vector<std::vector<double>> rows;
  std::size_t column(const std::string& name) const {
    return static_cast<std::size_t>(std::find(names.begin(), names.end(), name) - names.begin());
  }
};

TimeSeries readTimeSeries(const std::string& csv_path) {
  TimeSeries ts;
  std::ifstream in(csv_path);
  std::string line;
  std::getline(in, line);
  std::stringstream header(line);
  for (std::string name; std::getline(header, name, ',');) {
    ts.names.push_back(name);
  }
  while (std::getline(in, line)) {
    std::vector<double> v;
    std::stringstream row(line);
    for (std::string cell; std::getline(row, cell, ',');) {
      v.push_back(std::atof(cell.c_str()));
    }
    if (v.size() == ts.names.size()) {
      ts.rows.push_back(std::move(v));
    }
  }
  return ts;
}

// The largest fall of the object below where it should be [m] at or after t_s
// (object_desired_z_m - object_actual_z_m); -1 when no row is that late.
double largestDropAfter(const std::string& csv_path, double t_s) {
  const TimeSeries ts = readTimeSeries(csv_path);
  const std::size_t desired = ts.column("object_desired_z_m");
  const std::size_t actual = ts.column("object_actual_z_m");
  double drop = -1.0;
  for (const std::vector<double>& v : ts.rows) {
    if (v[0] >= t_s) {
      drop = std::max(drop, v[desired] - v[actual]);
    }
  }
  return drop;
}

// Four arms, centralized, agent 2's process killed at 5 s and its gripper let go: the launcher
// expects the kill, the simulator and the three survivors find it by its silence, the
// survivors take its share, and the object stays carried to the end (the target: a drop under
// 5 mm).
//
// The silence that counts is 0.2 s here, not the scenario's 50 ms. A live agent silent for
// longer than the rule is lost to it, and the release variant lets go for good at the first
// loss. A machine whose CPU is taken for tens of milliseconds at a time (steal time on a
// shared VM, emulated by `chrt -f 90 stress-ng --cpu 2 --cpu-load 35`) silenced live agents
// for 49-86 ms: released early, the object fell 7-11 mm, 2 of 3 runs (docs/faults.md, Agent
// lost). In process a 0.2 s detection drops the object 0.85 mm (docs/faults_model.md).
constexpr double kFourArmsSilenceS = 0.2;

TEST(AgentLost, FourArmsCarryOnWhenAgentTwoIsKilledAndLetsGo) {
  NodeRun run(
      "realtime", "shm_best_effort",
      {"timing.duration_s=6.5", "realtime.agent_lost_after_s=" + std::to_string(kFourArmsSilenceS)},
      std::string(COOP_SOURCE_DIR) + "/scenarios/faults/four_arms_release.yaml");
  const Outcome o = launch(run);
  ASSERT_EQ(o.exit_code, 0) << o.output;
  EXPECT_NE(o.output.find("agent 2: killed at step 5000"), std::string::npos) << o.output;
  EXPECT_NE(o.output.find("as the scenario's faults declare; real time: the others carry on"),
            std::string::npos)
      << o.output;
  const nlohmann::json summary = readJson(run.out + "/summary.json");
  const nlohmann::json& rt = summary["runtime"];
  // Agent 2, and no other for good (a stall past the silence on a loaded machine counts a node
  // lost until it is heard again).
  const nlohmann::json lost = lossOf(rt["simulator"]["peers_lost"], "node", "agent 2");
  ASSERT_FALSE(lost.is_null()) << rt["simulator"]["peers_lost"].dump();
  expectNoOtherLostAtEnd(rt["simulator"]["peers_lost"], "node", "agent 2");
  // Found by the lease (its bound at 1 kHz, in steps), or after the silence (0.2 s: 200
  // steps, less the few the killed agent's last command covers, and at most 0.5 s more on a
  // loaded machine).
  const LossRule rule;
  EXPECT_EQ(rt["simulator"]["losses_found_by"], rule.lease ? "liveliness lease" : "silence");
  const int silence_steps = static_cast<int>(kFourArmsSilenceS * 1000.0);
  const int earliest = rule.lease ? 5000 : 5000 + silence_steps - 10;
  const int latest =
      rule.lease ? 5000 + static_cast<int>(rule.boundMs(2.0)) + 1 : 5000 + silence_steps + 500;
  const int found = lost["lost_at_step"].get<int>();
  EXPECT_GE(found, earliest) << lost.dump();
  EXPECT_LE(found, latest) << lost.dump();
  EXPECT_EQ(lost["sign"], rule.sign) << lost.dump();
  EXPECT_EQ(lost["released_at_step"].get<int>(), found) << "the release variant lets go then";
  EXPECT_EQ(rt["agents"][1]["killed_by_the_scenario"], 2) << rt["agents"][1].dump();
  for (int i : {0, 2, 3}) {
    const nlohmann::json& all = rt["agents"][i]["agents_lost"];
    const nlohmann::json seen = lossOf(all, "agent", 2);
    ASSERT_FALSE(seen.is_null()) << "agent " << i + 1 << ": " << all.dump();
    // The simulator's word comes with the next state: the agents count the loss a period or two
    // after the simulator found it, never before.
    EXPECT_GE(seen["lost_at_step"].get<int>(), found) << seen.dump();
    EXPECT_LE(seen["lost_at_step"].get<int>(), found + 2) << seen.dump();
    EXPECT_EQ(seen["sign"], lost["sign"]) << seen.dump();
    EXPECT_TRUE(seen["lost_at_end"].get<bool>());
    expectNoOtherLostAtEnd(all, "agent", 2);
  }
  const double drop = largestDropAfter(run.out + "/timeseries.csv", 5.0);
  EXPECT_GE(drop, -0.005) << "no rows after the loss";
  EXPECT_LT(drop, 0.005) << "the object fell by more than 5 mm";
  std::printf("agent 2 killed at step 5000: found at step %d; largest drop after it %.3f mm\n",
              found, 1e3 * drop);
}

// Each arm's largest change of applied torque from one step to the next [N m] over
// [from_s, to_s), from the run's time series. Timing events are not the control law and are not
// judged, nor are the steps of settle_s after them, in which every arm's controller answers the
// object's motion: a safe torque that begins in the span, on any arm (a late command), and a gap
// of more than one row (the recorder, best effort, lost those between, which may hide a safe
// torque). Across one lost row, which the recorder often has at the rejoin, the change is
// judged per step: a safe torque hidden there begins and ends within it.
// Under `stress-ng --cpu 2 --io 1` this VM stops every SCHED_FIFO thread, cyclictest's too, for
// about 10 ms every 0.1 s; idle there are none. A safe torque an arm was on before the span
// (the killed arm's, up to its rejoin) is judged: its way out is the step the rejoin must not
// make.
struct TorqueSteps {
  std::vector<double> largest_n_m;  // by arm, from arm 1
  int timing_events = 0;
  int judged_steps = 0;
  int steps = 0;  // in the span
};

TorqueSteps largestTorqueSteps(const std::string& csv_path, std::size_t arms, double from_s,
                               double to_s, double period_s) {
  constexpr double kSettleS = 0.02;
  const TimeSeries ts = readTimeSeries(csv_path);
  std::vector<std::vector<std::size_t>> torque(arms);
  std::vector<std::size_t> safe(arms);
  for (std::size_t i = 0; i < arms; ++i) {
    const std::string a = "a" + std::to_string(i + 1) + "_";
    for (int j = 1; j <= 3; ++j) {
      torque[i].push_back(ts.column(a + "tau_applied_" + std::to_string(j) + "_n_m"));
    }
    safe[i] = ts.column(a + "safe_torque");
  }
  TorqueSteps out;
  out.largest_n_m.assign(arms, 0.0);
  std::vector<bool> earlier_spell(arms, false);  // on a safe torque since before from_s
  double last_event_s = -1e9;
  for (std::size_t r = 1; r < ts.rows.size() && ts.rows[r][0] < to_s; ++r) {
    const std::vector<double>& row = ts.rows[r];
    const double steps = std::round((row[0] - ts.rows[r - 1][0]) / period_s);
    bool event = steps > 2.0;
    for (std::size_t i = 0; i < arms; ++i) {
      const bool safe_now = row[safe[i]] != 0.0;
      earlier_spell[i] = (row[0] < from_s || earlier_spell[i]) && safe_now;
      event = event || (safe_now && !earlier_spell[i]);
    }
    if (row[0] < from_s) {
      continue;
    }
    ++out.steps;
    if (event) {
      last_event_s = row[0];
      ++out.timing_events;
    }
    if (row[0] - last_event_s < kSettleS) {
      continue;
    }
    ++out.judged_steps;
    for (std::size_t i = 0; i < arms; ++i) {
      for (std::size_t c : torque[i]) {
        out.largest_n_m[i] =
            std::max(out.largest_n_m[i], std::abs(row[c] - ts.rows[r - 1][c]) / steps);
      }
    }
  }
  return out;
}

// Agent 2 killed at 5 s and started again 1 s later with --rejoin: it joins the running carry,
// the simulator and the others count it back, and its arm's torque takes the share back
// without a step (the ramp's per-step change stays within the bound of docs/faults_model.md).
// At 500 Hz: four arms at 1 kHz keep this 2-core VM's SCHED_FIFO time near the kernel's 95 %
// cap, and its throttling stops every node for up to 50 ms once a second (docs/benchmarks.md,
// N arms); the safe torque those stalls give is a torque step that is not the rejoin's.
TEST(AgentLost, AKilledAgentRestartedRejoinsTheCarryWithoutATorqueStep) {
  NodeRun run("realtime", "shm_best_effort",
              {"timing.duration_s=14", "timing.control_rate_hz=500", "realtime.sensor_rate_hz=500",
               "faults.lost_agents.0.rejoin_after_s=1"},
              std::string(COOP_SOURCE_DIR) + "/scenarios/faults/four_arms_rejoin.yaml");
  const Outcome o = launch(run);
  ASSERT_EQ(o.exit_code, 0) << o.output;
  EXPECT_NE(o.output.find("agent 2 started again"), std::string::npos) << o.output;
  const nlohmann::json rt = readJson(run.out + "/summary.json")["runtime"];
  const int rejoined = rt["agents"][1]["rejoined_at_step"].get<int>();
  // 1 s after the kill, plus the new process's start and discovery: 0.6 to 1.2 s on an idle
  // machine, more than 3 s with a build beside it.
  const double dt = 1.0 / 500.0;
  EXPECT_GT(rejoined * dt, 6.0) << rt["agents"][1].dump();
  EXPECT_LT(rejoined * dt, 13.5) << rt["agents"][1].dump();
  const nlohmann::json lost = lossOf(rt["simulator"]["peers_lost"], "node", "agent 2");
  ASSERT_FALSE(lost.is_null()) << rt["simulator"]["peers_lost"].dump();
  // The latest return: a loaded machine may count an agent lost for a moment before the kill.
  EXPECT_GE(lost["last_back_at_step"].get<int>(), rejoined) << lost.dump();
  for (int i : {0, 2, 3}) {
    const nlohmann::json& all = rt["agents"][i]["agents_lost"];
    const nlohmann::json seen = lossOf(all, "agent", 2);
    ASSERT_FALSE(seen.is_null()) << all.dump();
    EXPECT_GE(seen["last_back_at_step"].get<int>(), rejoined) << seen.dump();
    EXPECT_FALSE(seen["lost_at_end"].get<bool>());
    expectNoOtherLostAtEnd(all, "agent", 2);
  }
  const std::string csv = run.out + "/timeseries.csv";
  const double t_rejoin = rejoined * dt;
  const TorqueSteps steps = largestTorqueSteps(csv, 4, t_rejoin, t_rejoin + 1.0, dt);
  // Without the ramp the share comes back in one step of about 0.04 N m (the kill's own step,
  // the other way); the ramp spreads it over 0.5 s.
  EXPECT_LT(steps.largest_n_m[1], 0.005) << "arm 2's torque jumped on rejoining";
  // The others hand the share back over the same ramp: without it arm 1's torque stepped by
  // 0.032 N m when it counted agent 2 back (measured).
  for (int arm : {1, 3, 4}) {
    EXPECT_LT(steps.largest_n_m[static_cast<std::size_t>(arm - 1)], 0.005) << "arm " << arm;
  }
  // A second of timing events would prove nothing: a quarter of its steps at least are judged
  // (`stress-ng --cpu 2 --io 1` leaves about two thirds).
  EXPECT_GE(4 * steps.judged_steps, steps.steps) << steps.timing_events << " timing events";
  std::printf(
      "rejoined at step %d; largest torque step over the next second by arm: %.5f %.5f %.5f "
      "%.5f N m; %d of %d steps judged (%d timing events)\n",
      rejoined, steps.largest_n_m[0], steps.largest_n_m[1], steps.largest_n_m[2],
      steps.largest_n_m[3], steps.judged_steps, steps.steps, steps.timing_events);
}

}  // namespace
}  // namespace coop
