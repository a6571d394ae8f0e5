// coop_recorder: subscribes to every topic and writes the run folder.
#include "node_cli.hpp"
#include "progress.hpp"

int main(int argc, char** argv) {
  using namespace coop::runtime;
  CLI::App app{
      "coop_recorder: subscribes to every topic of a run and writes the run folder "
      "(timeseries.csv, scenario.yaml, summary.json), as `coop run` does in process."};
  coop::programs::commonOptions(app, "coop_recorder");
  NodeCli cli;
  cli.add(app);
  std::string out;
  app.add_option("--out", out, "Run folder")->required();
  bool quiet = false;
  app.add_flag("--quiet", quiet, "No progress line");
  if (const auto rc = coop::programs::parse(app, argc, argv, "coop_recorder")) {
    return *rc;
  }
  installStopHandlers();
  return runNode("coop_recorder", [&] {
    Options o = cli.options(defaultProfilesFile());
    o.stop = &stopFlag();
    o.out_dir = out;
    const coop::Scenario s = coop::loadScenario(o.scenario_path, o.overrides);
    coop::programs::Progress progress(s.name, s.duration_s, quiet);
    o.on_recorded = [&progress](double t_s) { progress.update(t_s); };
    runRecorder(s, o);
    progress.done();
  });
}
