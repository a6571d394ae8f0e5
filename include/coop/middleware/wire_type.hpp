#pragma once
// The type support every endpoint registers: the generated PubSubType, with a deserialize that
// refuses what Fast CDR refuses (see compat::WireType). A refused sample is dropped by the
// reader instead of ending the process from its noexcept take.

#include "coop/middleware/fastdds_compat.hpp"

namespace coop::dds {

template <typename PubSub>
using WireType = compat::WireType<PubSub>;

}  // namespace coop::dds
