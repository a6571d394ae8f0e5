#include "coop/middleware/shared_memory.hpp"

#include <filesystem>
#include <fstream>

namespace coop::dds {

std::set<std::string> sharedMemorySegments() {
  std::set<std::string> names;
  std::error_code ec;
  for (const auto& entry : std::filesystem::directory_iterator("/dev/shm", ec)) {
    const std::string name = entry.path().filename().string();
    // Both versions' prefixes: a segment another version left behind is still ours to see.
    if (name.rfind("fastrtps_", 0) == 0 || name.rfind("sem.fastrtps_", 0) == 0 ||
        name.rfind("fastdds_", 0) == 0 || name.rfind("sem.fastdds_", 0) == 0 ||
        name.rfind("fast_datasharing_", 0) == 0) {
      names.insert(name);
    }
  }
  return names;
}

std::set<std::string> mappedSharedMemory() {
  std::set<std::string> names;
  std::error_code ec;
  for (const auto& process : std::filesystem::directory_iterator("/proc", ec)) {
    std::ifstream maps(process.path() / "maps");
    std::string line;
    while (std::getline(maps, line)) {
      const std::size_t at = line.find("/dev/shm/");
      if (at != std::string::npos) {
        std::string name = line.substr(at + 9);
        const std::size_t deleted = name.find(" (deleted)");
        names.insert(deleted == std::string::npos ? name : name.substr(0, deleted));
      }
    }
  }
  return names;
}

std::size_t removeStaleSegments(const std::set<std::string>& before) {
  const std::set<std::string> in_use = mappedSharedMemory();
  std::size_t removed = 0;
  for (const std::string& s : sharedMemorySegments()) {
    if (before.count(s) == 0 && in_use.count(s) == 0) {
      std::error_code ignored;  // gone already: nothing to do
      removed += std::filesystem::remove("/dev/shm/" + s, ignored) ? 1 : 0;
    }
  }
  return removed;
}

}  // namespace coop::dds
