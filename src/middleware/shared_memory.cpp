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

namespace {

// The /dev/shm name in a mapping line of /proc/<pid>/maps or an fd link, if there is one.
void addShmName(const std::string& text, std::set<std::string>& names) {
  const std::size_t at = text.find("/dev/shm/");
  if (at == std::string::npos) {
    return;
  }
  std::string name = text.substr(at + 9);
  const std::size_t deleted = name.find(" (deleted)");
  names.insert(deleted == std::string::npos ? name : name.substr(0, deleted));
}

}  // namespace

std::set<std::string> sharedMemoryInUse() {
  std::set<std::string> names;
  std::error_code ec;
  for (const auto& process : std::filesystem::directory_iterator("/proc", ec)) {
    std::ifstream maps(process.path() / "maps");
    std::string line;
    while (std::getline(maps, line)) {
      addShmName(line, names);
    }
    // Open and not mapped: Fast DDS's lock files (held with flock) and a segment between its
    // shm_open and its mmap.
    std::error_code fd_ec;
    for (const auto& fd : std::filesystem::directory_iterator(process.path() / "fd", fd_ec)) {
      std::error_code link_ec;
      const auto target = std::filesystem::read_symlink(fd.path(), link_ec);
      if (!link_ec) {
        addShmName(target.string(), names);
      }
    }
  }
  return names;
}

std::size_t removeStaleSegments(const std::set<std::string>& before) {
  const std::set<std::string> in_use = sharedMemoryInUse();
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
