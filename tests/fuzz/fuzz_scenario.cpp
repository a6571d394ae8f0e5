// Fuzz target: scenario file text -> loadScenario (parse and validate, never simulate). The text
// is written to a file per input, because the loader reads paths; the file sits beside a copy of
// the shipped arm file, so "arm_file: arms/phantom_omni.yaml" resolves as in scenarios/.
// Properties: a refused file throws ConfigError and the message starts with the file's path;
// anything else (another exception, a sanitizer report, a crash) is a finding. An accepted
// scenario also gives its effective YAML and every agent's controller configuration.

#include <cstddef>
#include <cstdint>
#include <filesystem>

#include "coop/core/scenario/scenario.hpp"
#include "coop/core/scenario/yaml_reader.hpp"
#include "fuzz_support.hpp"

namespace {

const coop::fuzz::ScratchDirectory& scenarioDirectory() {
  static const coop::fuzz::ScratchDirectory dir;
  static const bool arm_copied = [] {
    std::filesystem::create_directories(dir.path() / "arms");
    std::filesystem::copy_file(COOP_SOURCE_DIR "/scenarios/arms/phantom_omni.yaml",
                               dir.path() / "arms" / "phantom_omni.yaml",
                               std::filesystem::copy_options::overwrite_existing);
    return true;
  }();
  (void)arm_copied;
  return dir;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string path = (scenarioDirectory().path() / "scenario.yaml").string();
  coop::fuzz::writeFile(path, data, size);
  try {
    const coop::Scenario scenario = coop::loadScenario(path);
    const std::string effective = coop::effectiveScenarioYaml(scenario);
    for (std::size_t i = 0; i < scenario.agentCount(); ++i) {
      (void)coop::agentControllerConfig(scenario, i);
    }
    if (effective.empty()) {
      coop::fuzz::finding("an accepted scenario with an empty effective configuration");
    }
  } catch (const coop::ConfigError& e) {
    coop::fuzz::requireNamesFile(e.what(), path);
  }
  return 0;
}
