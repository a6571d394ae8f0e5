#pragma once
// Fast DDS's shared-memory segments in /dev/shm, and the sweep of those a killed participant
// left behind. `fastdds shm clean` removes only segments whose lock files say unused, and a
// SIGKILLed participant's port segments keep theirs; a segment no live process maps or holds
// open is free.

#include <set>
#include <string>

namespace coop::dds {

/// The names in /dev/shm that Fast DDS makes (transport ports, their semaphores, data sharing).
std::set<std::string> sharedMemorySegments();

/// The /dev/shm names some live process has mapped or open (from every /proc/<pid>/maps and
/// /proc/<pid>/fd): a lock file Fast DDS holds is open, not mapped.
std::set<std::string> sharedMemoryInUse();

/// Removes the Fast DDS segments and lock files that were not there `before` and that no live
/// process maps or holds open, so concurrent runs keep theirs; returns how many it removed.
std::size_t removeStaleSegments(const std::set<std::string>& before);

}  // namespace coop::dds
