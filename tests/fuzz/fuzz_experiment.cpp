// Fuzz target: experiment file text -> loadExperiment (parse, validate and expand the matrix,
// never run). The text is written to experiments/ of a scratch folder whose scenarios/ and
// profiles/ lead to the shipped ones, so the shipped files' "../scenarios/centralized.yaml"
// resolves as in the source tree. Properties: a refused file throws ConfigError and the message
// starts with the file's path; anything else (another exception, a sanitizer report, a crash) is
// a finding. An accepted file has at least one cell, each with a unique id, and every target
// names a load.

#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <set>
#include <string>

#include "coop/core/scenario/yaml_reader.hpp"
#include "coop/runtime/experiment_file.hpp"
#include "fuzz_support.hpp"

namespace {

const coop::fuzz::ScratchDirectory& experimentDirectory() {
  static const coop::fuzz::ScratchDirectory dir;
  static const bool linked = [] {
    std::filesystem::create_directories(dir.path() / "experiments");
    for (const char* folder : {"scenarios", "profiles"}) {
      std::filesystem::create_directory_symlink(std::filesystem::path(COOP_SOURCE_DIR) / folder,
                                                dir.path() / folder);
    }
    return true;
  }();
  (void)linked;
  return dir;
}

void checkAccepted(const coop::runtime::Experiment& e) {
  if (e.cells.empty()) {
    coop::fuzz::finding("an accepted experiment without a cell");
  }
  std::set<std::string> ids;
  for (const coop::runtime::ExperimentCell& cell : e.cells) {
    if (!ids.insert(cell.id).second) {
      coop::fuzz::finding("two cells share the id " + cell.id);
    }
    (void)coop::runtime::experimentLoad(cell.conditions.load);  // throws for a load not declared
  }
  for (const coop::runtime::Target& t : e.targets) {
    (void)coop::runtime::experimentLoad(t.load);
  }
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string path = (experimentDirectory().path() / "experiments" / "fuzz.yaml").string();
  coop::fuzz::writeFile(path, data, size);
  try {
    checkAccepted(coop::runtime::loadExperiment(path));
  } catch (const coop::ConfigError& e) {
    coop::fuzz::requireNamesFile(e.what(), path);
  }
  return 0;
}
