#include "coop/runtime/runtime.hpp"

#include <cstdio>
#include <exception>
#include <fstream>
#include <functional>
#include <memory>
#include <mutex>
#include <thread>

#include "coop/middleware/fastdds_compat.hpp"
#include "coop/middleware/security.hpp"
#include "coop/middleware/transports.hpp"
#include "coop/runtime/agent_node.hpp"
#include "coop/runtime/handshake.hpp"
#include "coop/runtime/middleware_report.hpp"
#include "coop/runtime/recorder_node.hpp"
#include "coop/runtime/simulator_node.hpp"

namespace coop::runtime {

namespace {

// In one process: what carries the samples, for the note on Fast DDS's thread priorities. A
// secure participant takes no intraprocess delivery (docs/security.md): its samples cross
// shared memory as a transport override's do.
std::string whoCarriesTheSamples(const Options& o) {
  const std::string& transport = o.profiles.overrides.transport;
  if (dds::profileSetDeclaresSecurity(o.profiles)) {
    return "with DDS Security they carry the samples: run a process per node for real time";
  }
  if (!transport.empty() && transport != dds::transportName(dds::Transport::kIntraprocess)) {
    return "with --transport " + transport +
           " they carry the samples: run a process per node for real time";
  }
  return "samples go by intraprocess delivery";
}

// A node made and connected to its peers; made anew while a security handshake stalls.
template <typename Node, typename... Args>
std::unique_ptr<Node> connected(const Args&... args) {
  return retryStalledHandshakes([&] {
    auto node = std::make_unique<Node>(args...);
    node->connect();
    return node;
  });
}

}  // namespace

nlohmann::json runSimulator(const Scenario& s, const Options& o) {
  return connected<SimulatorNode>(s, o)->run();
}

void checkFaultsRunnable(const Scenario& s, const Options& o) {
  if (s.faults.lost_agents.empty()) {
    return;
  }
  const std::string what = s.path + ": faults.lost_agents kills agent " +
                           std::to_string(s.faults.lost_agents[0].agent + 1) + " mid-run; ";
  if (o.mode != Mode::kRealTime) {
    throw RuntimeError(what +
                       "lockstep stops on a lost node: use --mode realtime, or `coop run` for "
                       "the in-process fault");
  }
  if (o.in_one_process) {
    throw RuntimeError(what + "with --in-process the kill would end every node: drop it");
  }
}

nlohmann::json runAgent(const Scenario& s, const Options& o, std::size_t agent) {
  checkFaultsRunnable(s, o);
  return connected<AgentNode>(s, o, agent)->run();
}

nlohmann::json runRecorder(const Scenario& s, const Options& o) {
  return connected<RecorderNode>(s, o)->run();
}

nlohmann::json mergeRuntimeStats(const std::string& out_dir, const nlohmann::json& runtime_stats) {
  const std::string path = out_dir + "/summary.json";
  nlohmann::json summary;
  {
    std::ifstream in(path);
    if (!in) {
      throw RuntimeError(path + ": missing; the recorder did not finish");
    }
    summary = nlohmann::json::parse(in);
  }
  summary["runtime"] = runtime_stats;
  nlohmann::json nodes{{"simulator", runtime_stats.value("simulator", nlohmann::json())}};
  if (runtime_stats.contains("agents")) {
    for (const nlohmann::json& a : runtime_stats.at("agents")) {
      if (a.contains("agent")) {
        nodes["agent_" + std::to_string(a.at("agent").get<int>())] = a;
      }
    }
  }
  nodes["recorder"] = summary.value("recorder_middleware", nlohmann::json());
  for (auto& [name, node] : nodes.items()) {
    node = node.is_object() && node.contains("middleware") ? node.at("middleware") : node;
  }
  summary.erase("recorder_middleware");
  summary["middleware"] = summarizeMiddleware(nodes);
  summary["fastdds_version"] = dds::compat::versionText();  // which middleware carried the run
  std::ofstream(path) << summary.dump(2) << "\n";
  return summary;
}

void writeStats(const Options& o, const nlohmann::json& stats) {
  if (!o.stats_file.empty()) {
    std::ofstream out(o.stats_file);
    out << stats.dump(2) << "\n";
    if (!out) {
      throw RuntimeError(o.stats_file + ": cannot be written");
    }
  }
}

nlohmann::json runInOneProcess(const Scenario& s, const Options& options) {
  Options o = options;
  o.in_one_process = true;
  o.profiles.overrides.without_liveliness = true;  // the nodes share this process's fate
  if (o.mode == Mode::kRealTime) {
    std::fprintf(stderr,
                 "coop: note: in one process only the nodes' own threads run at SCHED_FIFO; "
                 "Fast DDS's threads stay at normal priority (%s; docs/runtime.md, Design "
                 "notes)\n",
                 whoCarriesTheSamples(o).c_str());
  }
  std::mutex failure_lock;
  std::string failure;
  nlohmann::json summary;
  auto guarded = [&](const std::function<void()>& body) {
    return [&failure_lock, &failure, body] {
      try {
        body();
      } catch (const std::exception& e) {
        std::lock_guard<std::mutex> lock(failure_lock);
        if (failure.empty()) {
          failure = e.what();
        }
      }
    };
  };
  std::vector<std::thread> threads;
  nlohmann::json simulator_stats;
  std::vector<nlohmann::json> agent_stats(s.agentCount());
  threads.emplace_back(guarded([&] { summary = runRecorder(s, o); }));
  for (std::size_t i = 0; i < s.agentCount(); ++i) {
    threads.emplace_back(
        guarded([&s, &o, &agent_stats, i] { agent_stats[i] = runAgent(s, o, i); }));
  }
  threads.emplace_back(guarded([&] { simulator_stats = runSimulator(s, o); }));
  for (std::thread& t : threads) {
    t.join();
  }
  if (!failure.empty()) {
    throw RuntimeError(failure);
  }
  return mergeRuntimeStats(
      o.out_dir,
      {{"processes", "one (threads)"}, {"simulator", simulator_stats}, {"agents", agent_stats}});
}

}  // namespace coop::runtime
