#pragma once

#include <cstdlib>
#include <filesystem>
#include <string>

namespace coop::programs {

/// Where the programs' files are (profiles/, scenarios/, experiments/, scripts/):
/// $COOP_DATA_DIR when set; else the installed tree beside this binary
/// (`cmake --install`: <prefix>/bin/coop finds <prefix>/share/coop-dds); else the source tree
/// this binary was built from.
inline std::string dataDir() {
  if (const char* from_environment = std::getenv("COOP_DATA_DIR");
      from_environment != nullptr && *from_environment != '\0') {
    return from_environment;
  }
  std::error_code error;
  const std::filesystem::path program = std::filesystem::read_symlink("/proc/self/exe", error);
  if (!error) {
    const std::filesystem::path installed = program.parent_path() / COOP_DATA_DIR_FROM_BIN;
    if (std::filesystem::exists(installed / "profiles" / "coop.xml", error)) {
      return installed.lexically_normal().string();
    }
  }
  return COOP_SOURCE_DIR;
}

}  // namespace coop::programs
