// coop_recorder: subscribes to every topic and writes the run folder.
#include "node_cli.hpp"

int main(int argc, char** argv) {
  using namespace coop::runtime;
  CLI::App app{
      "coop_recorder: subscribes to every topic of a run and writes the run folder "
      "(timeseries.csv, scenario.yaml, summary.json), as `coop run` does in process."};
  NodeCli cli;
  cli.add(app);
  std::string out;
  app.add_option("--out", out, "Run folder")->required();
  CLI11_PARSE(app, argc, argv);
  installStopHandlers();
  return reportErrors("coop_recorder", [&] {
    Options o = cli.options(defaultProfilesFile());
    o.stop = &stopFlag();
    o.out_dir = out;
    const coop::Scenario s = coop::loadScenario(o.scenario_path, o.overrides);
    runRecorder(s, o);
  });
}
