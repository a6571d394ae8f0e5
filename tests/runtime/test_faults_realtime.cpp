// Faults of a running carry (docs/faults.md): a rogue publisher of bad samples, and nodes that
// die. In real time a bad sample is refused and counted per topic, and the run completes; in
// lockstep the same sample stops the run, naming topic and step. A simulator killed mid-run
// has every agent exit with "simulator lost" within the bound; a recorder killed mid-run in
// real time leaves the carry going, and the loss is reported.

#include <gtest/gtest.h>
#include <signal.h>
#include <unistd.h>

#include <atomic>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <functional>
#include <iterator>
#include <limits>
#include <map>
#include <memory>
#include <optional>
#include <regex>
#include <sstream>
#include <string>
#include <thread>

#include "../middleware/loopback_support.hpp"
#include "coop/core/run/loop_sides.hpp"
#include "coop/middleware/participant.hpp"
#include "coop/middleware/profiles.hpp"
#include "coop/msg/agentPubSubTypes.h"
#include "coop/msg/objectPubSubTypes.h"
#include "coop/msg/plantPubSubTypes.h"
#include "coop/runtime/child_process.hpp"
#include "coop/runtime/codec.hpp"
#include "coop/runtime/runtime.hpp"
#include "coop/runtime/topology.hpp"
#include "fake_peers.hpp"

namespace coop {
namespace {

using Clock = std::chrono::steady_clock;
using runtime::ChildOptions;
using runtime::ChildProcess;
const std::string kDecentralized = std::string(COOP_SOURCE_DIR) + "/scenarios/decentralized.yaml";
const std::string kProfiles = std::string(COOP_SOURCE_DIR) + "/profiles/coop.xml";

double secondsSince(Clock::time_point t) {
  return std::chrono::duration<double>(Clock::now() - t).count();
}

std::string readFile(const std::string& path) {
  std::ifstream in(path);
  return std::string(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
}

nlohmann::json readJson(const std::string& path) {
  std::ifstream in(path);
  return in ? nlohmann::json::parse(in) : nlohmann::json();
}

// One run's names: domain, topic prefix, run folder, and the arguments every node is given.
struct NodeRun {
  explicit NodeRun(const char* mode, const char* profile_set, std::vector<std::string> overrides,
                   const std::string& scenario = kDecentralized)
      : domain(dds::test::testDomain()),
        prefix(dds::test::testTopic()),
        profile(profile_set),
        realtime(std::string(mode) == "realtime") {
    std::string name = prefix;
    std::replace(name.begin(), name.end(), '/', '_');
    out = std::string(COOP_TEST_TMP_DIR) + "/" + name;
    std::filesystem::remove_all(out);
    args = {scenario,
            "--mode",
            mode,
            "--profile",
            profile_set,
            "--domain",
            std::to_string(domain),
            "--topic-prefix",
            prefix,
            "--step-timeout",
            "2"};
    for (const std::string& o : overrides) {
      args.insert(args.end(), {"--set", o});
    }
  }
  int domain;
  std::string prefix;
  std::string profile;
  bool realtime;
  std::string out;
  std::vector<std::string> args;
};

// A child process running `program` beside the coop binary, its output in `log`; it dies with
// this test (parent-death signal).
ChildProcess spawn(const std::string& program, const std::vector<std::string>& args,
                   const std::string& log) {
  std::vector<std::string> argv{std::filesystem::path(COOP_BINARY).parent_path().string() + "/" +
                                program};
  argv.insert(argv.end(), args.begin(), args.end());
  return ChildProcess(argv, ChildOptions{log, true, SIGKILL});
}

// Waits for `child` up to timeout_s; its exit code, or -1 (then killed) when it did not end.
int waitFor(ChildProcess& child, double timeout_s) {
  if (!child.waitFor(timeout_s)) {
    child.signal(SIGKILL);
    child.wait();
    return -1;
  }
  return child.exitCode();
}

// A listener outside the run that writes nothing: it watches the simulator's true object to
// know the run is under way. Its participant is not named as a node, so its readers count for
// no node's discovery wait: a reader that did could let a writer's node start before it had
// matched the node's reader it waits for, and in lockstep that reader would lose the run's
// first samples (docs/faults.md, the start of a run). A test of lost nodes watches with this
// one: a live writer of a topic that offers the lease (a Rogue's) would keep its dead node's
// topic alive to the lease rule (state writers "2 matched, 1 alive, 1 not alive").
class RunWatcher {
 public:
  explicit RunWatcher(const NodeRun& run)
      : prefix_(run.prefix),
        participant_(run.domain, profiles(run)),
        started_(participant_.reader<msg::ObjectStateMsgPubSubType>(
            runtime::topicName(prefix_, runtime::TopicKind::kObjectState, 0))) {}

  /// Blocks until the first true object comes (the run is under way); its step, or -1.
  std::int64_t waitForTheRun(double timeout_s) {
    const auto start = Clock::now();
    msg::ObjectStateMsg m;
    while (secondsSince(start) < timeout_s) {
      if (started_.takeNewest(m)) {
        return static_cast<std::int64_t>(m.header().sequence());
      }
      started_.waitForData(0.01);
    }
    return -1;
  }

  /// Blocks until the run has reached `step` (the simulator's true object says so); false
  /// after timeout_s.
  bool waitForStep(std::uint64_t step, double timeout_s) {
    const auto start = Clock::now();
    while (currentStep() < step) {
      if (secondsSince(start) > timeout_s) {
        return false;
      }
      started_.waitForData(0.01);
    }
    return true;
  }

  /// The run's current step, from the newest true object.
  std::uint64_t currentStep() {
    msg::ObjectStateMsg m;
    if (started_.takeNewest(m)) {
      step_ = m.header().sequence();
    }
    return step_;
  }

 protected:
  // The run's set, with the nodes' liveliness lease in real time: where Fast DDS watches
  // leases, a node's reader matches only writers that offer one.
  static dds::ProfileSelection profiles(const NodeRun& run) {
    dds::ProfileSelection p{kProfiles, run.profile};
    dds::loadProfileSet(p);
    runtime::Options o;
    o.profiles = p;
    o.mode = run.realtime ? runtime::Mode::kRealTime : runtime::Mode::kLockstep;
    dds::ProfileSelection watcher =
        runtime::nodeProfiles(loadScenario(kDecentralized), o, p.identity);
    watcher.run_node = false;  // a listener outside the run: it fills no node's match count
    return watcher;
  }
  std::string prefix_;
  dds::Participant participant_;

 private:
  dds::Reader<msg::ObjectStateMsgPubSubType> started_;
  std::uint64_t step_ = 0;
};

// A RunWatcher that also writes the samples a test spoils.
class Rogue : public RunWatcher {
 public:
  explicit Rogue(const NodeRun& run)
      : RunWatcher(run),
        command_(participant_.writer<msg::JointTorqueCommandMsgPubSubType>(
            runtime::topicName(prefix_, runtime::TopicKind::kCommand, 0))),
        reference_(participant_.writer<msg::ReferenceStateMsgPubSubType>(
            runtime::topicName(prefix_, runtime::TopicKind::kReference, 1))),
        state_(participant_.writer<msg::AgentStateMsgPubSubType>(
            runtime::topicName(prefix_, runtime::TopicKind::kState, 2))) {}

  /// A non-finite torque for agent 1 on its command topic, stamped with the current step.
  void badCommand() {
    const std::uint64_t k = currentStep();
    msg::JointTorqueCommandMsg c;
    runtime::codec::stamp(c.header(), 0, k, 1e-3 * static_cast<double>(k), msg::FRAME_AGENT_BASE);
    runtime::codec::encodeCommand({Vec3::Zero(), k, AgentStepStatus::kOk}, 0, c);
    c.torque()[1] = std::numeric_limits<double>::quiet_NaN();
    command_.write(c);
  }
  /// An infinite position in agent 2's reference, which agent 3 hears.
  void badReference() {
    const std::uint64_t k = currentStep();
    msg::ReferenceStateMsg r;
    runtime::codec::stamp(r.header(), 1, k, 1e-3 * static_cast<double>(k), msg::FRAME_WORLD);
    r.reference().pose().orientation().w(1.0);
    r.measured().pose().orientation().w(1.0);
    r.reference().pose().position().x(std::numeric_limits<double>::infinity());
    reference_.write(r);
  }
  /// A well-formed state of agent 3 for a step far beyond the run.
  void outOfRangeState() {
    msg::AgentStateMsg m;
    runtime::codec::stamp(m.header(), 2, 1000000000, 1e6, msg::FRAME_WORLD);
    m.tip().pose().orientation().w(1.0);
    m.joints().joint_count(3);
    m.agent_count(3);  // the team's size: only the step is out of range
    state_.write(m);
  }

 private:
  dds::Writer<msg::JointTorqueCommandMsgPubSubType> command_;
  dds::Writer<msg::ReferenceStateMsgPubSubType> reference_;
  dds::Writer<msg::AgentStateMsgPubSubType> state_;
};

// The node process of this run running `program` (its command line names the run's prefix).
pid_t pidOf(const std::string& program, const std::string& prefix) {
  for (const auto& e : std::filesystem::directory_iterator("/proc")) {
    const std::string pid = e.path().filename().string();
    if (pid.find_first_not_of("0123456789") != std::string::npos) {
      continue;
    }
    std::string cmd = readFile((e.path() / "cmdline").string());
    std::replace(cmd.begin(), cmd.end(), '\0', ' ');
    if (cmd.find("/" + program + " ") != std::string::npos &&
        cmd.find(" " + prefix + " ") != std::string::npos) {
      return static_cast<pid_t>(std::stol(pid));
    }
  }
  return -1;
}

void killRecorder(const NodeRun& run) {
  const pid_t recorder = pidOf("coop_recorder", run.prefix);
  ASSERT_GT(recorder, 0) << "the recorder is not running";
  EXPECT_EQ(kill(recorder, SIGKILL), 0);
}

struct Outcome {
  int exit_code = -1;
  std::string output;
  double took_s = 0.0;
};

// `coop launch` with the run's arguments; `during` runs beside it once it has started.
Outcome launch(const NodeRun& run, const std::function<void(pid_t)>& during = {}) {
  std::vector<std::string> args{"launch"};
  args.insert(args.end(), run.args.begin(), run.args.end());
  args.insert(args.end(), {"--out", run.out});
  const std::string log = run.out + ".log";
  const auto start = Clock::now();
  ChildProcess coop = spawn("coop", args, log);
  if (during) {
    during(coop.pid());
  }
  Outcome o;
  o.exit_code = waitFor(coop, 120.0);
  o.took_s = secondsSince(start);
  o.output = readFile(log);
  return o;
}

// The entry of `list` (peers_lost, agents_lost) whose `key` is `value`, or null.
nlohmann::json lossOf(const nlohmann::json& list, const char* key, const nlohmann::json& value) {
  for (const nlohmann::json& entry : list) {
    if (entry[key] == value) {
      return entry;
    }
  }
  return nlohmann::json();
}

// Every other entry ended with its node heard again.
void expectNoOtherLostAtEnd(const nlohmann::json& list, const char* key,
                            const nlohmann::json& value) {
  for (const nlohmann::json& entry : list) {
    if (entry[key] != value) {
      EXPECT_FALSE(entry["lost_at_end"].get<bool>()) << entry.dump();
    }
  }
}

// ---- a rogue publisher ---------------------------------------------------------------------

TEST(RoguePublisher, RealTimeRefusesItsSamplesCountsThemPerTopicAndCompletes) {
  NodeRun run("realtime", "shm_best_effort", {"timing.duration_s=4"});
  Rogue rogue(run);
  std::uint64_t sent = 0;
  const Outcome o = launch(run, [&](pid_t launcher) {
    ASSERT_GE(rogue.waitForTheRun(30.0), 0) << "the run never started";
    // Through the middle of the run, a bad reference every 5 ms and, between them, a bad
    // command and an out-of-range state every 0.5 ms (a second state writer once crashed agent 3
    // as it left: Participant::closeReaders). Those two
    // topics keep one sample, and the simulator's state (agent 1's command) replaces the rogue's
    // within a period: a node refuses a rogue sample only if it takes within that window. The
    // simulator and agent 3 take on arrival.
    const auto start = Clock::now();
    while (secondsSince(start) < 1.5 && waitpid(launcher, nullptr, WNOHANG) == 0) {
      rogue.badReference();
      for (int burst = 0; burst < 10; ++burst) {
        rogue.badCommand();
        rogue.outOfRangeState();
        std::this_thread::sleep_for(std::chrono::microseconds(500));
      }
      ++sent;
    }
  });
  ASSERT_EQ(o.exit_code, 0) << o.output;
  // This thread runs at normal priority beside the nodes' SCHED_FIFO loops: its sleeps overrun,
  // so it runs about 100 rounds of the 300 asked for (88-100 idle), and a few dozen are enough
  // for every count below.
  ASSERT_GE(sent, 20u);
  const nlohmann::json summary = readJson(run.out + "/summary.json");
  const nlohmann::json& topics = summary["middleware"]["topics"];
  // The simulator refused the commands, agent 3 the references.
  EXPECT_GT(topics["command"]["samples_rejected"].get<int>(), 0) << topics["command"].dump();
  EXPECT_GT(topics["reference"]["samples_rejected"].get<int>(), 0);
  // Agent 3 takes a state the moment one arrives, while it waits for its step's: a rogue state
  // replaced before that is never seen. It refused 0-6 per run (none in 4 of 10 runs), so the
  // count is printed, not asserted; FakePeers.RealTimeRefusesABadStateThenFallsBackToIts
  // SafeActionAndEndsOnTime refuses bad states deterministically.
  EXPECT_FALSE(topics.contains("desired")) << "no node reads the desired object's topic: it "
                                              "comes in the state";
  EXPECT_FALSE(summary["middleware"]["recorder_topics"].contains("command"))
      << "the recorder has the commands from the plant status";
  const nlohmann::json& rt = summary["runtime"];
  EXPECT_GT(rt["simulator"]["commands_rejected"][0].get<int>(), 0);
  EXPECT_EQ(rt["simulator"]["commands_rejected"][1].get<int>(), 0);
  EXPECT_GT(rt["agents"][2]["samples_rejected"].get<int>(), 0);
  // Agents 1 and 2 read nothing the rogue writes: agent 1 hears only the leader, and learns of
  // the others' losses from its states, not from their references.
  EXPECT_EQ(rt["agents"][0]["samples_rejected"].get<int>(), 0);
  EXPECT_EQ(rt["agents"][1]["samples_rejected"].get<int>(), 0);
  // The carry went on: the object followed, and no node was counted lost. The bound says it
  // went on, not how well (docs/benchmarks.md measures that): under load the rogue's stolen
  // history slots and the nodes' late periods add up (23.7 mm RMS seen in CI with a build
  // beside it; a lost grip leaves the object metres off).
  EXPECT_LT(summary["object"]["object_rms_vs_desired_m"].get<double>(), 0.05);
  // A node may be counted lost for a moment when a loaded machine stalls it past
  // agent_lost_after_s (50 ms); none may stay lost.
  for (const nlohmann::json& lost : rt["simulator"]["peers_lost"]) {
    EXPECT_FALSE(lost["lost_at_end"].get<bool>()) << lost.dump();
  }
  for (const nlohmann::json& agent : rt["agents"]) {
    for (const nlohmann::json& lost : agent["agents_lost"]) {
      EXPECT_FALSE(lost["lost_at_end"].get<bool>()) << lost.dump();
    }
  }
  std::printf(
      "rogue: %llu rounds (a reference, ten commands and ten states each); "
      "refused: command %d, reference %d, state %d\n",
      static_cast<unsigned long long>(sent), topics["command"]["samples_rejected"].get<int>(),
      topics["reference"]["samples_rejected"].get<int>(),
      topics["state"]["samples_rejected"].get<int>());
}

TEST(RoguePublisher, LockstepStopsOnItsSampleNamingTopicAndStep) {
  NodeRun run("lockstep", "reliable", {"timing.duration_s=20"});
  Rogue rogue(run);
  const Outcome o = launch(run, [&](pid_t) {
    ASSERT_GE(rogue.waitForTheRun(30.0), 0) << "the run never started";
    rogue.badCommand();
  });
  EXPECT_NE(o.exit_code, 0) << o.output;
  // The simulator names it (the recorder reads no command: it has them from the plant status).
  const std::regex named("agent 1's command at step [0-9]+.*non-finite");
  EXPECT_TRUE(std::regex_search(o.output, named)) << o.output;
  EXPECT_NE(o.output.find("stopping the others"), std::string::npos) << o.output;
}

// ---- a bad stretch on the state topic, at the node -----------------------------------------

// States 10 .. 29 of 80 are non-finite: the agent refuses each, counts it on its state topic,
// sends its safe action once the last good one is stale, and answers again when good states
// come back.
TEST(BadSamples, AStretchOfBadStatesGivesTheSafeActionThenTheAgentAnswersAgain) {
  runtime::Options o;
  o.profiles = {kProfiles, "shm_best_effort"};
  dds::loadProfileSet(o.profiles);
  // The fake simulator and the agent share this process (runInOneProcess's reason).
  o.profiles.overrides.without_liveliness = true;
  o.mode = runtime::Mode::kRealTime;
  o.domain = dds::test::testDomain();
  o.topic_prefix = dds::test::testTopic();
  o.discovery_timeout_s = 10;
  o.step_timeout_s = 3;
  // Centralized: nobody hears agent 1's reference, so it is not written. At
  // 200 Hz: this thread, at normal priority beside the agent's SCHED_FIFO threads, takes 1-2 ms
  // to write a step's three samples on a loaded VM, and at 1 kHz it fell behind the agent's
  // schedule by more than the stale limit, so the safe action (rightly) went on.
  const Scenario s = loadScenario(std::string(COOP_SOURCE_DIR) + "/scenarios/centralized.yaml",
                                  {"timing.control_rate_hz=200", "realtime.sensor_rate_hz=200",
                                   "timing.duration_s=0.4", "realtime.stale_periods=5"});
  const auto period = std::chrono::microseconds(static_cast<long>(1e6 * s.controlPeriod()));
  runtime::test::FakeSimulator sim(s, o, 0);
  nlohmann::json stats;
  std::string error;
  std::atomic<bool> finished{false};
  std::thread agent([&] {
    try {
      stats = runtime::runAgent(s, o, 0);
    } catch (const std::exception& e) {
      error = e.what();
    }
    finished = true;
  });
  if (!sim.waitReady()) {
    agent.join();
    FAIL() << "agent 1 never ready: " << error;
  }
  std::uint64_t stale_after_good = 0;  // safe actions sent once good states came back
  std::uint64_t ok_after_stretch = 0;
  std::uint64_t first_stale = 0;
  auto inspect = [&] {
    runtime::codec::Command c;
    while (sim.takeCommand(c, 0.0)) {
      if (c.status == AgentStepStatus::kStale) {
        first_stale = first_stale == 0 ? c.for_step : first_stale;
        stale_after_good += c.for_step >= 36 ? 1 : 0;
      }
      ok_after_stretch += c.status == AgentStepStatus::kOk && c.for_step >= 30 ? 1 : 0;
    }
  };
  const auto first = Clock::now();
  for (std::uint64_t k = 0; k < 80; ++k) {
    std::this_thread::sleep_until(first + static_cast<long>(k) * period);
    sim.sendStep(k, [k](msg::AgentStateMsg& m) {
      if (k >= 10 && k < 30) {
        m.joints().velocity()[0] = std::numeric_limits<double>::infinity();
      }
    });
    inspect();
  }
  while (!finished) {
    inspect();
    std::this_thread::sleep_for(std::chrono::microseconds(200));
  }
  agent.join();
  ASSERT_TRUE(error.empty()) << error;
  // A history of one may drop a few of the twenty; most reach the agent and are refused.
  EXPECT_GE(stats["samples_rejected"].get<int>(), 10);
  EXPECT_LE(stats["samples_rejected"].get<int>(), 20);
  int state_rejected = -1;
  for (const auto& r : stats["middleware"]["topics"]) {
    if (r["kind"] == "state") {
      state_rejected = r["samples_rejected"].get<int>();
    } else {
      EXPECT_EQ(r["samples_rejected"].get<int>(), 0) << r["topic"];
    }
  }
  EXPECT_EQ(state_rejected, stats["samples_rejected"].get<int>()) << "counted on its topic";
  // The safe action from the stale limit on (state 9 was the last good one): 20 bad periods
  // less the 5 of the limit, give or take the test thread's own timing: it runs at normal
  // priority, and under stress-ng its late states add safe actions (up to 40 of 80 seen).
  EXPECT_GE(stats["safe_action_periods"].get<int>(), 10);
  EXPECT_LE(stats["safe_action_periods"].get<int>(), 50);
  EXPECT_GE(first_stale, 14u) << "the safe action before the last good state was stale";
  // Fifty periods after the stretch; this thread, at normal priority, takes the commands from a
  // history of one and misses some (under stress-ng, up to three quarters of them).
  EXPECT_GE(ok_after_stretch, 5u) << "the agent did not answer again";
  // Forty-four periods after the stretch; a few safe actions when this thread is late.
  EXPECT_LE(stale_after_good, 10u) << "the safe action went on after good states came back";
}

// ---- nodes lost ----------------------------------------------------------------------------

struct Nodes {
  std::optional<ChildProcess> recorder;
  std::vector<ChildProcess> agents;
  std::optional<ChildProcess> simulator;
  std::string log_dir;
};

Nodes startNodes(const NodeRun& run, std::size_t agents) {
  Nodes n;
  n.log_dir = run.out + "_logs";
  std::filesystem::create_directories(n.log_dir);
  auto with = [&run](std::vector<std::string> extra) {
    std::vector<std::string> a = run.args;
    a.insert(a.end(), extra.begin(), extra.end());
    return a;
  };
  n.recorder = spawn("coop_recorder", with({"--out", run.out}), n.log_dir + "/recorder.log");
  for (std::size_t i = 1; i <= agents; ++i) {
    n.agents.push_back(spawn("coop_agent", with({"--agent", std::to_string(i)}),
                             n.log_dir + "/agent_" + std::to_string(i) + ".log"));
  }
  n.simulator = spawn("coop_simulator", with({}), n.log_dir + "/simulator.log");
  return n;
}

// How the nodes of a real-time run find a lost peer on this Fast DDS (docs/faults.md, Nodes
// lost): by the scenario's liveliness lease where it finds a dead writer, else by silence.
struct LossRule {
  bool lease = dds::compat::kLeaseFindsDeadWriters;
  double lease_s = loadScenario(kDecentralized).realtime.liveliness_lease_s;
  const char* sign = lease ? "liveliness lost" : "silent";
  /// The longest a loss may take to be found after the node's last sample [ms]: the lease, the
  /// stale limit's grace (3 periods), a period for the judging loop and a period for Fast
  /// DDS's lease timer, and one stop of the kernel's real-time throttling (50 ms, which held up
  /// the four-arm run's finding once in 10: docs/faults.md); or the step timeout (2 s) and two
  /// periods.
  double boundMs(double step_timeout_s) const {
    return lease ? 1e3 * lease_s + 5.0 + 50.0 : 1e3 * step_timeout_s + 2.0;
  }
};

// The node programs as the launcher starts them, without it: the agents' own reaction is what
// is tested. The bound: the lease, or without one the step timeout (2 s here) of silence
// (docs/faults.md); the agents are given that and 2 s to leave DDS.
TEST(NodesLost, RealTimeAgentsExitWithSimulatorLostWithinTheBound) {
  const LossRule rule;
  NodeRun run("realtime", "shm_best_effort", {"timing.duration_s=20"});
  RunWatcher watcher(run);  // only to see the run under way
  Nodes nodes = startNodes(run, 3);
  const std::int64_t first = watcher.waitForTheRun(30.0);
  ASSERT_GE(first, 0) << "the run never started";
  ASSERT_TRUE(watcher.waitForStep(static_cast<std::uint64_t>(first) + 1000, 10.0))
      << "the run stopped before its second second";
  const auto killed = Clock::now();
  ASSERT_EQ(kill(nodes.simulator->pid(), SIGKILL), 0);
  waitFor(*nodes.simulator, 5.0);
  const double bound_s = 2.0 + 2.0;
  for (std::size_t i = 0; i < nodes.agents.size(); ++i) {
    const int code = waitFor(nodes.agents[i], bound_s + 5.0);
    const double took = secondsSince(killed);
    const std::string log = readFile(nodes.log_dir + "/agent_" + std::to_string(i + 1) + ".log");
    EXPECT_EQ(code, 1) << log;
    EXPECT_LT(took, bound_s) << log;
    const std::regex said("agent " + std::to_string(i + 1) +
                          ": simulator lost \\(([a-z ]+)\\): no state since t=[0-9.]+ s \\(step "
                          "[0-9]+\\), ([0-9.]+) ms before the loss was found");
    std::smatch m;
    ASSERT_TRUE(std::regex_search(log, m, said)) << log;
    // Its lease or its silence found it, within the bound (the agent judges the simulator once
    // a period). The time is counted from the last state, which came before the kill.
    EXPECT_EQ(m[1].str(), rule.sign) << log;
    EXPECT_GE(std::stod(m[2].str()), rule.lease ? 0.5 * 1e3 * rule.lease_s : 2000.0) << log;
    EXPECT_LE(std::stod(m[2].str()), rule.boundMs(2.0)) << log;
    std::printf("agent %zu: exited %.3f s after the kill; %s ms of silence when found\n", i + 1,
                took, m[2].str().c_str());
  }
  // The recorder ends by itself once the simulator is gone (its status unmatched or silent).
  EXPECT_NE(waitFor(*nodes.recorder, 30.0), -1);
}

// The simulator finds the recorder lost by its lease, or without one by the silence of its
// heartbeat (the step timeout, 2 s here), and the run goes on.
TEST(NodesLost, RealTimeRunGoesOnWithoutItsRecorderAndReportsTheLoss) {
  NodeRun run("realtime", "shm_best_effort", {"timing.duration_s=6"});
  RunWatcher watcher(run);
  std::int64_t killed_at_step = -1;
  const Outcome o = launch(run, [&](pid_t) {
    const std::int64_t first = watcher.waitForTheRun(30.0);
    ASSERT_GE(first, 0) << "the run never started";
    ASSERT_TRUE(watcher.waitForStep(static_cast<std::uint64_t>(first) + 1000, 10.0))
        << "the run stopped before its second second";
    killed_at_step = static_cast<std::int64_t>(watcher.currentStep());  // the step at the kill
    killRecorder(run);
  });
  EXPECT_EQ(o.exit_code, 1) << "a run without its record is not a success";
  EXPECT_NE(o.output.find("recorder (pid"), std::string::npos) << o.output;
  EXPECT_NE(o.output.find("real time: the run goes on without it"), std::string::npos) << o.output;
  EXPECT_NE(o.output.find("the simulator and every agent finished"), std::string::npos) << o.output;
  EXPECT_EQ(o.output.find("stopping the others"), std::string::npos) << o.output;
  // The simulator ran every step and says when it lost the recorder.
  const nlohmann::json sim = readJson(run.out + "/runtime/simulator.json");
  ASSERT_FALSE(sim.is_null()) << o.output;
  EXPECT_EQ(sim["steps"].get<int>(), 6000);
  // The recorder, lost for good; a live node silent past its rule for a moment (the host may
  // stop this VM's CPUs for 100 ms under load: docs/benchmarks.md, Soak) counts lost until it
  // is heard again, and must end heard again.
  const nlohmann::json lost = lossOf(sim["peers_lost"], "node", "recorder");
  ASSERT_FALSE(lost.is_null()) << sim["peers_lost"].dump();
  EXPECT_TRUE(lost["lost_at_end"].get<bool>()) << lost.dump();
  expectNoOtherLostAtEnd(sim["peers_lost"], "node", "recorder");
  // Killed about 1 s into the run, found by its lease at once or 2 s of silence later.
  const LossRule rule;
  EXPECT_GT(lost["lost_at_t_s"].get<double>(), rule.lease ? 0.5 : 2.5);
  EXPECT_LT(lost["lost_at_t_s"].get<double>(), rule.lease ? 2.5 : 5.5);
  EXPECT_EQ(lost["sign"], rule.sign);
  // In steps of 1 ms from the run's step at the kill (the true object seen there comes a step
  // or two after the simulator wrote it).
  const std::int64_t found_after = lost["lost_at_step"].get<std::int64_t>() - killed_at_step;
  EXPECT_LE(found_after, static_cast<std::int64_t>(rule.boundMs(2.0)) + 5) << lost.dump();
  for (int i = 1; i <= 3; ++i) {
    const nlohmann::json agent =
        readJson(run.out + "/runtime/agent_" + std::to_string(i) + ".json");
    // The run went on: most periods answered. How many on time is the bench's figure
    // (docs/benchmarks.md); beside a disk-heavy job 81-90 % were.
    EXPECT_GT(agent["answered_in_period"].get<int>(), 3000) << agent.dump();
  }
  EXPECT_FALSE(std::filesystem::exists(run.out + "/summary.json"));
  std::printf(
      "recorder killed at step %lld, lost at t=%.3f s (%s), %lld steps later; the launch took "
      "%.2f s for a 6 s run\n",
      static_cast<long long>(killed_at_step), lost["lost_at_t_s"].get<double>(),
      lost["sign"].get<std::string>().c_str(), static_cast<long long>(found_after), o.took_s);
}

// The recorder is part of the lockstep barrier (the simulator runs at most a window ahead of
// it): its loss stops the run, and the launcher names it.
TEST(NodesLost, LockstepStopsWhenTheRecorderIsLost) {
  NodeRun run("lockstep", "reliable", {"timing.duration_s=30"});
  RunWatcher watcher(run);
  const Outcome o = launch(run, [&](pid_t) {
    const std::int64_t first = watcher.waitForTheRun(30.0);
    ASSERT_GE(first, 0) << "the run never started";
    // Lockstep runs at normal priority: beside stress-ng it may take seconds for a few steps.
    ASSERT_TRUE(watcher.waitForStep(static_cast<std::uint64_t>(first) + 20, 30.0))
        << "the run stopped before step " << first + 20;
    killRecorder(run);
  });
  if (HasFailure()) {  // the wait above failed: the run's own words say why
    std::printf("the run's output:\n%s\n", o.output.c_str());
  }
  EXPECT_NE(o.exit_code, 0);
  EXPECT_NE(o.output.find("recorder (pid"), std::string::npos) << o.output;
  EXPECT_NE(o.output.find("stopping the others"), std::string::npos) << o.output;
}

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
