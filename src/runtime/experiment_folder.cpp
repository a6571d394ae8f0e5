// The results folder's own files: experiment.json, each run's run.json and whether it says the
// run is done, and what --fresh removes.

#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

#include "coop/runtime/experiment_plan.hpp"

namespace coop::runtime {
namespace {

namespace fs = std::filesystem;

// The files scripts/experiment_report.py writes, removed by --fresh with the runs.
const char* const kReportFiles[] = {"report.md",          "report.json",
                                    "latency_cdf.png",    "error_vs_loss.png",
                                    "error_vs_delay.png", "error_vs_sensor_rate.png"};

// What makes two runs the same run: the command without the program's path, the domain and the
// run folder, which may differ between invocations (another build, a moved results folder).
std::vector<std::string> runIdentity(std::vector<std::string> command) {
  if (!command.empty()) {
    command.erase(command.begin());
  }
  for (std::size_t k = 0; k + 1 < command.size(); ++k) {
    if (command[k] == "--domain" || command[k] == "--out") {
      command[k + 1].clear();
    }
  }
  return command;
}

// ---- experiment.json ----------------------------------------------------------------------

nlohmann::json targetsJson(const Experiment& e) {
  nlohmann::json targets = nlohmann::json::array();
  for (const Target& t : e.targets) {
    targets.push_back({{"load", t.load},
                       {"metric", t.metric},
                       {"op", t.is_max ? "<=" : ">="},
                       {"limit", t.limit}});
  }
  return targets;
}

nlohmann::json conditionsJson(const ExperimentConditions& c) {
  return {{"mode", c.mode},
          {"transport", c.transport},
          {"reliability", c.reliability},
          {"history_depth", c.history_depth},
          {"deadline_ms", c.deadline_ms},
          {"sensor_rate_hz", c.sensor_rate_hz},
          {"loss_percent", c.loss_percent},
          {"delay_mean_s", c.delay_mean_s},
          {"delay_amplitude_s", c.delay_amplitude_s},
          {"control_rate_hz", c.control_rate_hz},
          {"load", c.load},
          {"variant", c.variant}};
}

nlohmann::json experimentJson(const Experiment& e, const Plan& plan) {
  nlohmann::json cells = nlohmann::json::array();
  for (const CellPlan& c : plan.cells) {
    nlohmann::json varied = nlohmann::json::array();
    for (const auto& [key, value] : c.varied) {
      varied.push_back({key, value});
    }
    cells.push_back({{"id", c.id},
                     {"build", c.build.name},
                     {"control_rate_hz", c.control_rate_hz},
                     {"scenario_file", absolutePath(c.cell->scenario_file)},
                     {"scenario_name", c.scenario_name},
                     {"baseline", c.baseline},
                     {"profile", c.cell->profile},
                     {"conditions", conditionsJson(c.cell->conditions)},
                     {"overrides", c.cell->overrides},
                     {"varied", varied},
                     {"command", c.command}});
  }
  nlohmann::json builds = nlohmann::json::array();
  for (const Build& b : plan.builds) {
    builds.push_back({{"name", b.name}, {"coop", b.coop}});
  }
  return {{"name", e.name},
          {"description", e.description},
          {"file", absolutePath(e.file)},
          {"overrides", e.overrides},
          {"duration_s", e.duration_s},
          {"repeats", e.repeats},
          {"cyclictest", e.cyclictest},
          {"targets", targetsJson(e)},
          {"builds", builds},
          {"cells", cells}};
}

}  // namespace

// Written beside and renamed into place: an interrupted write never leaves half a file that a
// resume would read.
void writeFileAtomically(const std::string& path, const std::string& text) {
  const std::string partial = path + ".partial";
  {
    std::ofstream out(partial, std::ios::binary | std::ios::trunc);
    out << text;
    if (!out.flush()) {
      throw std::runtime_error("cannot write " + partial);
    }
  }
  fs::rename(partial, path);
}

nlohmann::json readJsonOrNull(const std::string& path) {
  std::ifstream in(path);
  if (!in) {
    return nullptr;
  }
  nlohmann::json value = nlohmann::json::parse(in, nullptr, false);
  return value.is_discarded() ? nlohmann::json() : value;
}

// A done run's wall time; nothing when the run is not done. Done: it ended with exit code 0,
// left its summary.json, and was this same run (an edited experiment file, say a new
// duration, makes it a new one).
std::optional<double> doneWallSeconds(const RunPlan& run) {
  const nlohmann::json info = readJsonOrNull(run.folder + "/run.json");
  if (!info.is_object() || !fs::exists(run.folder + "/summary.json")) {
    return std::nullopt;
  }
  const auto code = info.find("exit_code");
  const auto command = info.find("command");
  if (code == info.end() || !code->is_number_integer() || code->get<int>() != 0 ||
      command == info.end() || !command->is_array()) {
    return std::nullopt;
  }
  std::vector<std::string> recorded;
  for (const auto& arg : *command) {
    if (!arg.is_string()) {
      return std::nullopt;
    }
    recorded.push_back(arg.get<std::string>());
  }
  if (runIdentity(recorded) != runIdentity(run.command)) {
    return std::nullopt;
  }
  // A baseline build named by another path is another comparison, not a moved results folder.
  if (run.program_is_identity && (recorded.empty() || recorded.front() != run.command.front())) {
    return std::nullopt;
  }
  const auto wall = info.find("wall_s");
  return wall != info.end() && wall->is_number() ? wall->get<double>() : 0.0;
}

// --fresh: the runs, the baselines and the report go; nothing else of the folder is touched.
void removeEarlierResults(const std::string& out_dir) {
  fs::remove_all(out_dir + "/cells");
  fs::remove_all(out_dir + "/baselines");
  for (const char* file : kReportFiles) {
    fs::remove(out_dir + "/" + file);
  }
}

void writeExperimentFiles(const Experiment& e, const Plan& plan, const std::string& out_dir) {
  fs::create_directories(out_dir);
  fs::copy_file(e.file, out_dir + "/experiment.yaml", fs::copy_options::overwrite_existing);
  writeFileAtomically(out_dir + "/experiment.json", experimentJson(e, plan).dump(2) + "\n");
}

}  // namespace coop::runtime
