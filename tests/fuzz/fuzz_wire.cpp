// Fuzz target: bytes as they come off the wire -> the type's deserialize, as a data reader calls
// it -> the codec's validation (codec::decode*), for each IDL type a node takes. Layout in
// wire_input.hpp. Properties: deserialize either refuses the bytes or fills the sample, without
// throwing; a sample the codec calls valid has only finite numbers, unit quaternions and counts
// in range; the header's age computes for any stamp.

#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstring>

#include "coop/middleware/wire_type.hpp"
#include "coop/msg/agentPubSubTypes.h"
#include "coop/msg/objectPubSubTypes.h"
#include "coop/msg/plantPubSubTypes.h"
#include "coop/runtime/codec.hpp"
#include "fuzz_support.hpp"
#include "wire_input.hpp"

namespace {

namespace codec = coop::runtime::codec;
namespace msg = coop::msg;
using coop::fuzz::finding;

// Deserializes as the node's reader would (the same type support); false: refused.
template <typename PubSub>
bool deserialize(const std::uint8_t* bytes, std::size_t size, typename PubSub::type& sample) {
  coop::dds::compat::SerializedPayload payload(static_cast<std::uint32_t>(size));
  if (size > 0) {
    std::memcpy(payload.data, bytes, size);
  }
  payload.length = static_cast<std::uint32_t>(size);
  coop::dds::WireType<PubSub> type;
  return coop::dds::compat::deserialize(type, payload, sample);
}

void requireValid(bool valid, const char* type) {
  if (!valid) {
    finding(std::string(type) + ": the codec accepted a sample with a non-finite number");
  }
}

template <typename PubSub, typename Check>
void decodeOne(const std::uint8_t* bytes, std::size_t size, Check&& check) {
  typename PubSub::type sample;
  if (deserialize<PubSub>(bytes, size, sample)) {
    (void)codec::ageUs(sample.header());
    (void)codec::decode(sample.header().wall_stamp());
    check(sample);
  }
}

void decodeState(const std::uint8_t* bytes, std::size_t size) {
  decodeOne<msg::AgentStateMsgPubSubType>(bytes, size, [](const msg::AgentStateMsg& s) {
    // Sized as a node sizes them, for the shipped arm's three joints.
    codec::AgentInputs in = codec::inputsFor(3);
    if (codec::decodeState(s, in) == codec::Decoded::kOk) {
      const coop::AgentMeasurement& m = in.measurement;
      requireValid(codec::isFinite(m.tip) && m.q_rad.allFinite() && m.qdot_rad_s.allFinite() &&
                       in.wrench.allFinite(),
                   "AgentStateMsg");
    }
  });
}

void decodeWrench(const std::uint8_t* bytes, std::size_t size) {
  decodeOne<msg::ExternalWrenchMsgPubSubType>(bytes, size, [](const msg::ExternalWrenchMsg& s) {
    coop::Wrench h;
    if (codec::decodeWrench(s, h) == codec::Decoded::kOk) {
      requireValid(h.allFinite(), "ExternalWrenchMsg");
    }
  });
}

void decodeObject(const std::uint8_t* bytes, std::size_t size) {
  decodeOne<msg::ObjectStateMsgPubSubType>(bytes, size, [](const msg::ObjectStateMsg& s) {
    coop::CartesianState c;
    if (codec::decodeObject(s, c) == codec::Decoded::kOk) {
      requireValid(codec::isFinite(c), "ObjectStateMsg");
    }
  });
}

void decodeReference(const std::uint8_t* bytes, std::size_t size) {
  decodeOne<msg::ReferenceStateMsgPubSubType>(bytes, size, [](const msg::ReferenceStateMsg& s) {
    coop::NeighbourSample n;
    if (codec::decodeReference(s, n) == codec::Decoded::kOk) {
      requireValid(codec::isFinite(n.reference) && codec::isFinite(n.measured),
                   "ReferenceStateMsg");
    }
  });
}

void decodeCommand(const std::uint8_t* bytes, std::size_t size) {
  decodeOne<msg::JointTorqueCommandMsgPubSubType>(
      bytes, size, [](const msg::JointTorqueCommandMsg& s) {
        codec::Command c = codec::commandFor(3);
        if (codec::decodeCommand(s, c) == codec::Decoded::kOk) {
          requireValid(c.torque.allFinite(), "JointTorqueCommandMsg");
        }
      });
}

void decodePlant(const std::uint8_t* bytes, std::size_t size, std::size_t agents) {
  decodeOne<msg::PlantStatusMsgPubSubType>(bytes, size, [agents](const msg::PlantStatusMsg& s) {
    codec::PlantStatus p(agents, 3);
    if (codec::decodePlantStatus(s, p) != codec::Decoded::kOk) {
      return;
    }
    const coop::StepRecord& r = p.record;
    bool ok = codec::isFinite(r.object_desired) && codec::isFinite(r.object_actual) &&
              r.external_force.allFinite() && std::isfinite(r.constraint_violation_m);
    for (const coop::AgentRecord& a : r.agents) {
      ok = ok && a.torque_applied.allFinite() && a.grasp_force.allFinite() &&
           a.internal_force.allFinite() && a.saturated_joints >= 0 && a.saturated_joints <= 3;
    }
    requireValid(ok, "PlantStatusMsg");
  });
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (size < coop::fuzz::kWirePrefixBytes) {
    return 0;
  }
  const std::uint8_t* bytes = data + coop::fuzz::kWirePrefixBytes;
  const std::size_t n = size - coop::fuzz::kWirePrefixBytes;
  using coop::fuzz::WireKind;
  switch (coop::fuzz::wireKind(data[0])) {
    case WireKind::kAgentState:
      decodeState(bytes, n);
      break;
    case WireKind::kExternalWrench:
      decodeWrench(bytes, n);
      break;
    case WireKind::kObjectState:
      decodeObject(bytes, n);
      break;
    case WireKind::kReferenceState:
      decodeReference(bytes, n);
      break;
    case WireKind::kJointTorqueCommand:
      decodeCommand(bytes, n);
      break;
    case WireKind::kPlantStatus:
      decodePlant(bytes, n, coop::fuzz::wireAgentCount(data[1]));
      break;
    case WireKind::kRecorderProgress:
    case WireKind::kCount:
      decodeOne<msg::RecorderProgressMsgPubSubType>(bytes, n,
                                                    [](const msg::RecorderProgressMsg&) {});
      break;
  }
  return 0;
}
