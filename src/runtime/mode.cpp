// The modes' one word table (options.hpp), in a file of its own so that what reads the words
// (the experiment file's reader, in the fuzz build too) needs none of the nodes.

#include <string>
#include <vector>

#include "coop/core/parameter/rule.hpp"
#include "coop/runtime/options.hpp"

namespace coop::runtime {

const char* modeName(Mode mode) noexcept {
  return mode == Mode::kLockstep ? "lockstep" : "realtime";
}

namespace {
constexpr parameter::WordTable<Mode, 2> kModes{{Mode::kLockstep, Mode::kRealTime}, modeName};
}  // namespace

bool modeFromName(const std::string& name, Mode& mode) noexcept {
  return kModes.fromWord(name, mode);
}

const std::vector<std::string>& modeNames() {
  static const std::vector<std::string> names = kModes.words();
  return names;
}

}  // namespace coop::runtime
