// What every node checks of its mode and profile set before it creates a participant
// (handshake.hpp, checkMode): a choice that could not work, or would change nothing, is refused
// with the file, the set and the option named.

#include <gtest/gtest.h>

#include <string>

#include "coop/middleware/profiles.hpp"
#include "coop/runtime/handshake.hpp"

namespace coop::runtime {
namespace {

Options optionsFor(const char* set, Mode mode) {
  Options o;
  o.profiles = {std::string(COOP_SOURCE_DIR) + "/profiles/coop.xml", set};
  dds::loadProfileSet(o.profiles);
  o.mode = mode;
  return o;
}

std::string refusal(const Options& o) {
  try {
    checkMode(o);
  } catch (const RuntimeError& e) {
    return e.what();
  }
  return "";
}

TEST(ModeChecks, ADeadlineOverrideOnASetWithoutADeadlineIsRefusedByName) {
  Options o = optionsFor("shm_best_effort", Mode::kRealTime);
  o.profiles.overrides.deadline_s = 0.01;
  const std::string message = refusal(o);
  EXPECT_NE(message.find("coop.xml: profile set 'shm_best_effort' declares no deadline for "
                         "--deadline-ms (deadline_ms) to change"),
            std::string::npos)
      << message;
}

TEST(ModeChecks, ADeadlineOverrideOnASetWithADeadlineIsTaken) {
  Options o = optionsFor("strict_deadline", Mode::kRealTime);
  o.profiles.overrides.deadline_s = 0.01;
  EXPECT_EQ(refusal(o), "");
}

TEST(ModeChecks, LockstepRefusesAHistoryTooShortForItsWindow) {
  const std::string message = refusal(optionsFor("shm_best_effort", Mode::kLockstep));
  EXPECT_NE(message.find("keeps a history of 1 samples; lockstep needs at least 8"),
            std::string::npos)
      << message;
}

}  // namespace
}  // namespace coop::runtime
