#pragma once
// Shared by the fuzz targets: a scratch directory of the process's own for the loaders that read
// files, and the checks every refused input must pass.

#include <unistd.h>

#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>

namespace coop::fuzz {

/// A directory of this process's own, on tmpfs where there is one (a file per input is then a
/// copy in memory), removed when the process exits normally.
class ScratchDirectory {
 public:
  ScratchDirectory() {
    const std::filesystem::path base = std::filesystem::is_directory("/dev/shm")
                                           ? "/dev/shm"
                                           : std::filesystem::temp_directory_path();
    path_ = base / ("coop-fuzz-" + std::to_string(getpid()));
    std::filesystem::create_directories(path_);
  }
  ~ScratchDirectory() {
    std::error_code ignored;
    std::filesystem::remove_all(path_, ignored);
  }
  ScratchDirectory(const ScratchDirectory&) = delete;
  ScratchDirectory& operator=(const ScratchDirectory&) = delete;
  const std::filesystem::path& path() const noexcept { return path_; }

 private:
  std::filesystem::path path_;
};

inline void writeFile(const std::filesystem::path& path, const std::uint8_t* data,
                      std::size_t size) {
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  out.write(reinterpret_cast<const char*>(data), static_cast<std::streamsize>(size));
}

/// A property the input broke: abort, so libFuzzer saves the input (and a replay fails).
[[noreturn]] inline void finding(const std::string& what) {
  std::fprintf(stderr, "fuzz finding: %s\n", what.c_str());
  std::abort();
}

/// A loader's error must say which file it is about, first ("<file>: ...").
inline void requireNamesFile(const std::string& message, const std::string& file) {
  if (message.rfind(file + ": ", 0) != 0) {
    finding("an error that does not start with its file '" + file + "': " + message);
  }
}

}  // namespace coop::fuzz
