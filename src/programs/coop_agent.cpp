// coop_agent: one arm's controller (admittance + NTSM + load distribution) as a DDS participant.
#include "node_cli.hpp"

int main(int argc, char** argv) {
  using namespace coop::runtime;
  CLI::App app{
      "coop_agent: one agent's controller; hears its neighbours' references over the "
      "scenario's graph and publishes its reference and joint-torque command."};
  coop::programs::commonOptions(app, "coop_agent");
  NodeCli cli;
  cli.add(app);
  int agent = 0;
  app.add_option("--agent", agent, "Agent number, 1 .. N")
      ->required()
      ->check(CLI::Range(1, 1000))
      ->default_str("");  // required: 0 is only the unset value
  bool rejoin = false;
  app.add_flag("--rejoin", rejoin,
               "Join a running real-time run, after this agent was lost: start from the arm's "
               "present state and take the share back over the fault's rejoin_ramp_s");
  if (const auto rc = coop::programs::parse(app, argc, argv, "coop_agent")) {
    return *rc;
  }
  installStopHandlers();
  return runNode("coop_agent", [&] {
    Options o = cli.options(defaultProfilesFile());
    o.stop = &stopFlag();
    o.rejoin = rejoin;
    const coop::Scenario s = coop::loadScenario(o.scenario_path, o.overrides);
    writeStats(o, runAgent(s, o, static_cast<std::size_t>(agent - 1)));
  });
}
