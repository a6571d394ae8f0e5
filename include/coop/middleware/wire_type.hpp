#pragma once
// The type support every endpoint registers: the generated PubSubType, with a deserialize that
// refuses what Fast CDR refuses. The generated deserialize catches only a payload too short for
// the type; Fast CDR 1.0 throws BadParamException for an encapsulation header it does not know
// (a first byte other than 0, or a kind byte it does not know, e.g. 0x80), and that would leave a
// reader's take (noexcept) and end the process. A refused sample is dropped by the reader.

#include <fastcdr/exceptions/Exception.h>
#include <fastdds/rtps/common/SerializedPayload.h>

namespace coop::dds {

template <typename PubSub>
class WireType final : public PubSub {
 public:
  bool deserialize(eprosima::fastrtps::rtps::SerializedPayload_t* payload, void* data) override {
    try {
      return PubSub::deserialize(payload, data);
    } catch (const eprosima::fastcdr::exception::Exception&) {
      return false;
    }
  }
};

}  // namespace coop::dds
