#pragma once
// The wire target's input layout, shared with the seed writer: byte 0 names the type, byte 1 the
// agent count the plant status is checked against, the rest is the CDR payload as a reader
// receives it (encapsulation header first).

#include <cstddef>
#include <cstdint>

namespace coop::fuzz {

enum class WireKind : std::uint8_t {
  kAgentState,
  kExternalWrench,
  kObjectState,
  kReferenceState,
  kJointTorqueCommand,
  kPlantStatus,
  kRecorderProgress,
  kCount,
};

constexpr std::size_t kWirePrefixBytes = 2;

inline WireKind wireKind(std::uint8_t byte) noexcept {
  return static_cast<WireKind>(byte % static_cast<std::uint8_t>(WireKind::kCount));
}
/// 1 .. MAX_AGENTS (24), as a scenario's agent count.
inline std::size_t wireAgentCount(std::uint8_t byte) noexcept {
  return static_cast<std::size_t>(byte % 24) + 1;
}

}  // namespace coop::fuzz
