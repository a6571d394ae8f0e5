// coop_simulator: the plant, the leader's trajectory and the external force as a DDS participant.
#include "node_cli.hpp"

int main(int argc, char** argv) {
  using namespace coop::runtime;
  CLI::App app{
      "coop_simulator: steps the cooperative plant and publishes every agent's state, "
      "external wrench and the desired object; applies the agents' torque commands."};
  coop::programs::commonOptions(app, "coop_simulator");
  NodeCli cli;
  cli.add(app);
  if (const auto rc = coop::programs::parse(app, argc, argv, "coop_simulator")) {
    return *rc;
  }
  installStopHandlers();
  return runNode("coop_simulator", [&] {
    Options o = cli.options(defaultProfilesFile());
    o.stop = &stopFlag();
    const coop::Scenario s = coop::loadScenario(o.scenario_path, o.overrides);
    const nlohmann::json stats = runSimulator(s, o);
    writeStats(o, stats);
    std::cerr << "coop_simulator: done, " << stats["steps"] << " steps\n";
  });
}
