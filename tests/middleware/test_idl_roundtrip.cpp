// Round-trip and boundedness checks for every type of the coop::msg data model (idl/*.idl).
//
// Each type is filled with distinct non-zero values, serialized through its generated
// PubSubType, deserialized into a fresh object and compared. A separate check proves the fill
// functions themselves are complete, because a field left at its default would round-trip
// trivially and hide a serialization bug.
//
// To add a type: write a fill() overload and add its PubSubType to AllTypes.

#include <gtest/gtest.h>

#include <cstdint>
#include <cstring>

#include "coop/middleware/fastdds_compat.hpp"
#include "coop/msg/agent.h"
#include "coop/msg/agentPubSubTypes.h"
#include "coop/msg/bounds.h"
#include "coop/msg/geometry.h"
#include "coop/msg/geometryPubSubTypes.h"
#include "coop/msg/header.h"
#include "coop/msg/headerPubSubTypes.h"
#include "coop/msg/keyedPubSubTypes.h"
#include "coop/msg/object.h"
#include "coop/msg/objectPubSubTypes.h"
#include "coop/msg/plantPubSubTypes.h"
#include "msg_fill.hpp"

// Without this the generated is_bounded() override is compiled out and the base class answers
// false, which would silently disable data-sharing.
#ifndef TOPIC_DATA_TYPE_API_HAS_IS_BOUNDED
#error "Fast DDS TopicDataType has no is_bounded(); data-sharing checks need Fast DDS >= 2.1"
#endif

namespace {

namespace msg = coop::msg;
using coop::msg::test::fill;
using coop::msg::test::ValueSource;
using SerializedPayload_t = coop::dds::compat::SerializedPayload;
namespace compat = coop::dds::compat;

// CDR encapsulation header that precedes the body in every payload.
constexpr uint32_t kEncapsulationSize = 4;

// ---- the typed suite ----------------------------------------------------------------------

// Parameterised by the generated PubSubType; its `type` typedef names the message.
using AllTypes =
    ::testing::Types<msg::Vector3PubSubType, msg::PointPubSubType, msg::QuaternionPubSubType,
                     msg::PosePubSubType, msg::TwistPubSubType, msg::AccelPubSubType,
                     msg::WrenchPubSubType, msg::CartesianStatePubSubType, msg::TimePubSubType,
                     msg::HeaderPubSubType, msg::JointStatePubSubType, msg::AgentStateMsgPubSubType,
                     msg::ExternalWrenchMsgPubSubType, msg::ReferenceStateMsgPubSubType,
                     msg::JointTorqueCommandMsgPubSubType, msg::ObjectStateMsgPubSubType,
                     msg::AgentPlantStatusPubSubType, msg::PlantStatusMsgPubSubType,
                     msg::RecorderProgressMsgPubSubType>;

template <typename PubSub>
class IdlRoundTrip : public ::testing::Test {
 protected:
  static typename PubSub::type filled() {
    typename PubSub::type m;
    ValueSource source;
    fill(m, source);
    return m;
  }

  // Serialized size of `m` according to the generated code, encapsulation included.
  uint32_t size_of(typename PubSub::type& m) { return compat::serializedSize(pub_sub_, m); }

  PubSub pub_sub_;
};

TYPED_TEST_SUITE(IdlRoundTrip, AllTypes);

TYPED_TEST(IdlRoundTrip, RoundTripPreservesEveryField) {
  using Msg = typename TypeParam::type;
  Msg sent = TestFixture::filled();
  ASSERT_NE(sent, Msg{}) << "fill() left the sample at its default value";

  const uint32_t size = this->size_of(sent);
  SerializedPayload_t payload(size);
  ASSERT_TRUE(compat::serialize(this->pub_sub_, sent, payload));
  EXPECT_EQ(payload.length, size);

  Msg received;
  ASSERT_TRUE(compat::deserialize(this->pub_sub_, payload, received));
  EXPECT_EQ(received, sent);
}

// The size provider must be exact (a smaller payload must be refused, not overrun) and within
// the maximum the type advertises, which is what fixed-size data-sharing buffers are cut to.
TYPED_TEST(IdlRoundTrip, SerializedSizeIsExactAndWithinMaximum) {
  using Msg = typename TypeParam::type;
  Msg sent = TestFixture::filled();
  const uint32_t size = this->size_of(sent);
  ASSERT_GT(size, kEncapsulationSize);
  EXPECT_LE(size, compat::maxSerializedSize(this->pub_sub_));

  SerializedPayload_t too_small(size - 1);
  EXPECT_FALSE(compat::serialize(this->pub_sub_, sent, too_small));
}

// Data-sharing delivery in Fast DDS 2.9 requires a bounded type without key. fastddsgen 2.3
// reports any struct with an enum member as unbounded, hence the integer fields for FrameKind
// and ObjectStateKind in the IDL; this test fails if such a member comes back.
TYPED_TEST(IdlRoundTrip, IsBoundedAndUnkeyed) {
  EXPECT_TRUE(this->pub_sub_.is_bounded());
  EXPECT_FALSE(compat::hasKey(this->pub_sub_));
  EXPECT_GT(compat::maxSerializedSize(this->pub_sub_), kEncapsulationSize);
}

// Guards the fill functions: every 32-bit word of the payload that belongs to a field must be
// non-zero after fill(). Which words belong to fields is learnt from the generated code, not
// from the fill: decode a body of 0xAB bytes and encode it again into a zeroed buffer; field
// bytes come back as 0xAB, alignment padding stays zero.
TYPED_TEST(IdlRoundTrip, FillSetsEveryField) {
  using Msg = typename TypeParam::type;

  Msg blank;
  const uint32_t size = this->size_of(blank);
  SerializedPayload_t pattern_in(size);
  ASSERT_TRUE(compat::serialize(this->pub_sub_, blank, pattern_in));
  ASSERT_EQ(pattern_in.length, size);
  std::memset(pattern_in.data + kEncapsulationSize, 0xAB, size - kEncapsulationSize);
  Msg pattern;
  ASSERT_TRUE(compat::deserialize(this->pub_sub_, pattern_in, pattern));
  SerializedPayload_t field_mask(size);
  ASSERT_TRUE(compat::serialize(this->pub_sub_, pattern, field_mask));
  ASSERT_EQ(field_mask.length, size);

  Msg sent = TestFixture::filled();
  SerializedPayload_t payload(size);
  ASSERT_TRUE(compat::serialize(this->pub_sub_, sent, payload));
  ASSERT_EQ(payload.length, size);

  uint32_t field_words = 0;
  for (uint32_t offset = kEncapsulationSize; offset + 4 <= size; offset += 4) {
    uint32_t mask_word = 0;
    std::memcpy(&mask_word, field_mask.data + offset, sizeof mask_word);
    if (mask_word == 0) {
      continue;  // alignment padding
    }
    ++field_words;
    uint32_t word = 0;
    std::memcpy(&word, payload.data + offset, sizeof word);
    EXPECT_NE(word, 0u) << "CDR body offset " << offset - kEncapsulationSize
                        << ": fill() leaves this field at zero";
  }
  // Sanity of the mask itself: the fields cover most of the body.
  EXPECT_GE(field_words * 4 * 4, (size - kEncapsulationSize) * 3);
}

}  // namespace

namespace {

// The keyed variant exists only to measure keyed against one-topic-per-agent (bench_dds.py): it
// must be keyed, still bounded, and carry its sample intact.
TEST(KeyedAgentState, IsKeyedBoundedAndRoundTrips) {
  coop::msg::KeyedAgentStateMsgPubSubType type;
  EXPECT_TRUE(compat::hasKey(type));
  EXPECT_TRUE(type.is_bounded());
  coop::msg::KeyedAgentStateMsg sent;
  sent.agent_id(3);
  ValueSource values;
  fill(sent.sample(), values);
  SerializedPayload_t payload(compat::maxSerializedSize(type));
  ASSERT_TRUE(compat::serialize(type, sent, payload));
  coop::msg::KeyedAgentStateMsg received;
  ASSERT_TRUE(compat::deserialize(type, payload, received));
  EXPECT_TRUE(received == sent);
}

}  // namespace
