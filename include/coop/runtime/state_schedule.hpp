#pragma once
// Whether a state that came off the wire can be the simulator's, judged against the agent's
// own period and the simulator's schedule (when its step 0 was published). Pure, for the
// agent's real-time loop and its tests.
#include <cstdint>

namespace coop::runtime {

struct StateSchedule {
  double step0_s;             // when the simulator published step 0 [s, monotonic]
  double period_s;            // the control period [s]
  std::uint64_t stale_steps;  // the stale limit [steps]
};

/// A state of `step` published at `published_s` [s, monotonic] reaches an agent in `period`,
/// `quiet_s` after the last state it took. Within the stale limit ahead of the period it is in
/// range. Further ahead it is the simulator's only if it was published no earlier than its
/// step's time on the schedule (less the stale limit): then the agent is the one behind (a stall
/// of its thread), and refusing the simulator's states would starve it. A state claiming a step
/// the schedule has not reached yet is not the simulator's (a rogue writer, or a corrupt header)
/// and is set aside, unless the agent has taken no state for the stale limit: then its schedule
/// is the one in doubt (the simulator's first steps all came late, a stall at the start, and the
/// schedule taken from them is later than the simulator's own), and the state is taken, which
/// moves the schedule to it. Otherwise every state of the simulator would be set aside for good.
inline bool stateInRange(std::uint64_t step, double published_s, std::uint64_t period,
                         const StateSchedule& schedule, double quiet_s) noexcept {
  if (step <= period + schedule.stale_steps + 1) {
    return true;
  }
  if (quiet_s > static_cast<double>(schedule.stale_steps) * schedule.period_s) {
    return true;
  }
  const double earliest_s =
      schedule.step0_s +
      (static_cast<double>(step) - static_cast<double>(schedule.stale_steps)) * schedule.period_s;
  return published_s >= earliest_s;
}

}  // namespace coop::runtime
