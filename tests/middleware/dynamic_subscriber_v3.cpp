// dynamic_subscriber for Fast DDS 3 (dynamic_subscriber.cpp is the Fast DDS 2.9 one): a
// subscriber that knows no generated code. It learns the type of one topic at run time, the way
// a generic DDS tool does, reads one sample as DynamicData and prints every field. It links only
// Fast DDS (never coop_idl), so the TypeObjects it decodes with can only come from the writer's
// participant.
//
//   dynamic_subscriber <domain> <topic> <timeout_s>
//
// Fast DDS 3 runs the TypeLookup client itself: on discovering a writer whose discovery data
// carries a TypeInformation it asks the writer's participant for the TypeObjects of the type
// and of every type it depends on, puts them into the process-wide TypeObjectRegistry, and only
// then reports the writer to on_data_writer_discovery. This tool takes the TypeObject from the
// registry there and builds the DynamicType from it.
//
// Output, on success (exit 0): "type <name>", then one line "<path> <value>" per leaf field in
// declaration order, arrays as path[i], doubles with 17 significant digits. Exit 1 when no
// type or no sample arrived in time (the reason on stderr), 2 on bad arguments.

#include <chrono>
#include <condition_variable>
#include <cstdint>
#include <cstdlib>
#include <fastdds/dds/core/ReturnCode.hpp>
#include <fastdds/dds/core/Time_t.hpp>
#include <fastdds/dds/domain/DomainParticipant.hpp>
#include <fastdds/dds/domain/DomainParticipantFactory.hpp>
#include <fastdds/dds/domain/DomainParticipantListener.hpp>
#include <fastdds/dds/subscriber/DataReader.hpp>
#include <fastdds/dds/subscriber/SampleInfo.hpp>
#include <fastdds/dds/subscriber/Subscriber.hpp>
#include <fastdds/dds/topic/Topic.hpp>
#include <fastdds/dds/topic/TypeSupport.hpp>
#include <fastdds/dds/xtypes/dynamic_types/DynamicData.hpp>
#include <fastdds/dds/xtypes/dynamic_types/DynamicDataFactory.hpp>
#include <fastdds/dds/xtypes/dynamic_types/DynamicPubSubType.hpp>
#include <fastdds/dds/xtypes/dynamic_types/DynamicType.hpp>
#include <fastdds/dds/xtypes/dynamic_types/DynamicTypeBuilder.hpp>
#include <fastdds/dds/xtypes/dynamic_types/DynamicTypeBuilderFactory.hpp>
#include <fastdds/dds/xtypes/dynamic_types/DynamicTypeMember.hpp>
#include <fastdds/dds/xtypes/dynamic_types/MemberDescriptor.hpp>
#include <fastdds/dds/xtypes/dynamic_types/TypeDescriptor.hpp>
#include <fastdds/dds/xtypes/type_representation/ITypeObjectRegistry.hpp>
#include <fastdds/dds/xtypes/type_representation/TypeObject.hpp>
#include <iomanip>
#include <iostream>
#include <memory>
#include <mutex>
#include <sstream>
#include <string>
#include <type_traits>
#include <utility>

#include "dynamic_subscriber_common.hpp"

namespace {

namespace fdds = eprosima::fastdds::dds;
using coop_dynamic_subscriber::Arguments;
namespace xtypes = eprosima::fastdds::dds::xtypes;
using Clock = std::chrono::steady_clock;

/// What the participant's listener learnt, handed to the main thread.
struct Discovered {
  std::mutex mutex;
  std::condition_variable changed;
  bool writer_seen = false;            // a writer of the topic was discovered at all
  bool type_information_seen = false;  // one with a complete TypeInformation, types looked up
  xtypes::TypeInformation type_information;
  std::string type_name;
};

/// Keeps the TypeInformation of the first writer of the topic whose type lookup succeeded.
/// Fast DDS 3 calls on_data_writer_discovery after its TypeLookup client has finished with the
/// writer, and clears the TypeInformation when the lookup failed, so an assigned one means its
/// TypeObjects are in the registry. Nothing is built here: this is a discovery thread.
class TypeListener final : public fdds::DomainParticipantListener {
 public:
  TypeListener(std::string topic, Discovered& out) : topic_(std::move(topic)), out_(out) {}

  void on_data_writer_discovery(fdds::DomainParticipant*,
                                eprosima::fastdds::rtps::WriterDiscoveryStatus reason,
                                const fdds::PublicationBuiltinTopicData& info,
                                bool& should_be_ignored) override {
    should_be_ignored = false;
    if (info.topic_name.to_string() != topic_ ||
        (reason != eprosima::fastdds::rtps::WriterDiscoveryStatus::DISCOVERED_WRITER &&
         reason != eprosima::fastdds::rtps::WriterDiscoveryStatus::CHANGED_QOS_WRITER)) {
      return;
    }
    std::lock_guard<std::mutex> lock(out_.mutex);
    out_.writer_seen = true;
    // Only the complete kind names the members; the minimal one hashes their names.
    if (out_.type_information_seen || !info.type_information.assigned() ||
        info.type_information.type_information.complete().typeid_with_size().type_id()._d() !=
            xtypes::EK_COMPLETE) {
      return;
    }
    out_.type_information_seen = true;
    out_.type_information = info.type_information.type_information;
    out_.type_name = info.type_name.to_string();
    out_.changed.notify_all();
  }

 private:
  std::string topic_;
  Discovered& out_;
};

/// The DynamicType of the complete TypeObject `info` names, from the registry the TypeLookup
/// client filled (it resolves the member types through the registry too); null and the reason
/// in `why` if it cannot be built.
fdds::DynamicType::_ref_type buildType(const xtypes::TypeInformation& info, std::string& why) {
  xtypes::TypeObject object;
  if (fdds::DomainParticipantFactory::get_instance()->type_object_registry().get_type_object(
          info.complete().typeid_with_size().type_id(), object) != fdds::RETCODE_OK) {
    why = "its TypeObject is not in the registry";
    return nullptr;
  }
  fdds::DynamicTypeBuilder::_ref_type builder =
      fdds::DynamicTypeBuilderFactory::get_instance()->create_type_w_type_object(object);
  fdds::DynamicType::_ref_type type = builder ? builder->build() : nullptr;
  if (!type) {
    why = "no DynamicType could be built from its TypeObject";
  }
  return type;
}

fdds::TypeDescriptor::_ref_type descriptorOf(const fdds::DynamicType::_ref_type& type) {
  fdds::TypeDescriptor::_ref_type descriptor{fdds::traits<fdds::TypeDescriptor>::make_shared()};
  type->get_descriptor(descriptor);
  return descriptor;
}

/// `type` with its aliases (typedefs) resolved: the DynamicData of an alias member is that of
/// the aliased type.
fdds::DynamicType::_ref_type resolveAlias(fdds::DynamicType::_ref_type type) {
  while (type && type->get_kind() == fdds::TK_ALIAS) {
    type = descriptorOf(type)->base_type();
  }
  return type;
}

/// The kind a leaf of `type` is read as: an enum is held as the integer type of its literals.
fdds::TypeKind leafKind(const fdds::DynamicType::_ref_type& type) {
  fdds::DynamicTypeMember::_ref_type literal;
  if (type->get_kind() != fdds::TK_ENUM ||
      type->get_member_by_index(literal, 0) != fdds::RETCODE_OK) {
    return type->get_kind();
  }
  fdds::MemberDescriptor::_ref_type descriptor{fdds::traits<fdds::MemberDescriptor>::make_shared()};
  literal->get_descriptor(descriptor);
  return resolveAlias(descriptor->type())->get_kind();
}

/// Prints the value that getter `get` reads for member `id`; false if it cannot be read.
template <typename T>
bool printValue(fdds::DynamicData& data,
                fdds::ReturnCode_t (fdds::DynamicData::*get)(T&, fdds::MemberId), fdds::MemberId id,
                std::ostream& out) {
  T value{};
  if ((data.*get)(value, id) != fdds::RETCODE_OK) {
    return false;
  }
  // One-byte integers as numbers, not characters; bool prints 1 or 0 as in the 2.9 tool.
  if constexpr (std::is_same_v<T, std::uint8_t> || std::is_same_v<T, std::int8_t>) {
    out << static_cast<int>(value);
  } else {
    out << value;
  }
  return true;
}

/// Prints primitive `kind` member `id` of `data` (a struct or an array); false for a kind this
/// program does not decode or a value that cannot be read.
bool printLeaf(fdds::DynamicData& data, fdds::MemberId id, fdds::TypeKind kind, std::ostream& out) {
  using D = fdds::DynamicData;
  switch (kind) {
    case fdds::TK_BOOLEAN:
      return printValue(data, &D::get_boolean_value, id, out);
    case fdds::TK_BYTE:
      return printValue(data, &D::get_byte_value, id, out);
    case fdds::TK_INT8:
      return printValue(data, &D::get_int8_value, id, out);
    case fdds::TK_UINT8:
      return printValue(data, &D::get_uint8_value, id, out);
    case fdds::TK_INT16:
      return printValue(data, &D::get_int16_value, id, out);
    case fdds::TK_UINT16:
      return printValue(data, &D::get_uint16_value, id, out);
    case fdds::TK_INT32:
      return printValue(data, &D::get_int32_value, id, out);
    case fdds::TK_UINT32:
      return printValue(data, &D::get_uint32_value, id, out);
    case fdds::TK_INT64:
      return printValue(data, &D::get_int64_value, id, out);
    case fdds::TK_UINT64:
      return printValue(data, &D::get_uint64_value, id, out);
    case fdds::TK_FLOAT32:
      return printValue(data, &D::get_float32_value, id, out);
    case fdds::TK_FLOAT64:
      return printValue(data, &D::get_float64_value, id, out);
    case fdds::TK_CHAR8:
      return printValue(data, &D::get_char8_value, id, out);
    case fdds::TK_STRING8:
      return printValue(data, &D::get_string_value, id, out);
    default:
      return false;
  }
}

bool printData(fdds::DynamicData& data, const fdds::DynamicType::_ref_type& type,
               const std::string& path, std::ostream& out);

/// Member `id` of `data`, of type `type`, at `path`: a leaf line, or its own fields.
bool printMember(fdds::DynamicData& data, fdds::MemberId id,
                 const fdds::DynamicType::_ref_type& declared, const std::string& path,
                 std::ostream& out) {
  const fdds::DynamicType::_ref_type type = resolveAlias(declared);
  const fdds::TypeKind kind = type->get_kind();
  if (kind == fdds::TK_STRUCTURE || kind == fdds::TK_ARRAY) {
    fdds::DynamicData::_ref_type child = data.loan_value(id);
    if (!child) {
      std::cerr << "dynamic_subscriber: cannot read member " << path << "\n";
      return false;
    }
    const bool ok = printData(*child, type, path, out);
    data.return_loaned_value(child);
    return ok;
  }
  std::ostringstream value;
  value << std::setprecision(17);
  if (!printLeaf(data, id, leafKind(type), value)) {
    std::cerr << "dynamic_subscriber: " << path << ": type kind " << static_cast<int>(kind)
              << " is not decoded\n";
    return false;
  }
  out << path << ' ' << value.str() << '\n';
  return true;
}

/// The fields of `data`, a struct or an array of type `type`, under `path` ("" for the top).
bool printData(fdds::DynamicData& data, const fdds::DynamicType::_ref_type& type,
               const std::string& path, std::ostream& out) {
  if (type->get_kind() == fdds::TK_ARRAY) {
    // A multi-dimensional array is indexed flat, as the 2.9 tool printed it.
    const fdds::TypeDescriptor::_ref_type descriptor = descriptorOf(type);
    std::uint32_t count = 1;
    for (const std::uint32_t bound : descriptor->bound()) {
      count *= bound;
    }
    bool ok = true;
    for (std::uint32_t i = 0; i < count && ok; ++i) {
      ok = printMember(data, i, descriptor->element_type(), path + "[" + std::to_string(i) + "]",
                       out);
    }
    return ok;
  }
  bool ok = true;
  for (std::uint32_t i = 0; i < type->get_member_count() && ok; ++i) {
    fdds::DynamicTypeMember::_ref_type member;
    fdds::MemberDescriptor::_ref_type descriptor{
        fdds::traits<fdds::MemberDescriptor>::make_shared()};
    ok = type->get_member_by_index(member, i) == fdds::RETCODE_OK &&
         member->get_descriptor(descriptor) == fdds::RETCODE_OK;
    const std::string name = member ? member->get_name().to_string() : "";
    ok = ok && printMember(data, member->get_id(), descriptor->type(),
                           path.empty() ? name : path + "." + name, out);
  }
  return ok;
}

/// Waits until the listener has a type for the topic and builds it; null (the reason on
/// stderr) when none came before `deadline`.
fdds::DynamicType::_ref_type waitForType(Discovered& found, const Arguments& a,
                                         Clock::time_point deadline,
                                         xtypes::TypeInformation& type_information,
                                         std::string& type_name) {
  std::unique_lock<std::mutex> lock(found.mutex);
  if (!found.changed.wait_until(lock, deadline, [&found] { return found.type_information_seen; })) {
    std::cerr << "dynamic_subscriber: no type for topic '" << a.topic << "' within " << a.timeout_s
              << " s (type information "
              << (found.writer_seen ? "not usable: no writer's type lookup succeeded"
                                    : "never received: no writer discovered")
              << ")\n";
    return nullptr;
  }
  type_information = found.type_information;
  type_name = found.type_name;
  lock.unlock();
  std::string why;
  fdds::DynamicType::_ref_type type = buildType(type_information, why);
  if (!type) {
    std::cerr << "dynamic_subscriber: type '" << type_name << "' of topic '" << a.topic
              << "' received, but " << why << "\n";
  }
  return type;
}

/// A best-effort reader (it matches either kind of writer) of `type` on the topic; null if it
/// cannot be made. The reader announces the writer's TypeInformation, so the two match as
/// the same type.
fdds::DataReader* createReader(fdds::DomainParticipant& participant, const Arguments& a,
                               const fdds::DynamicType::_ref_type& type,
                               const xtypes::TypeInformation& type_information,
                               const std::string& type_name) {
  if (participant.find_type(type_name).empty()) {
    fdds::TypeSupport support(new fdds::DynamicPubSubType(type, type_information));
    if (support.register_type(&participant, type_name) != fdds::RETCODE_OK) {
      return nullptr;
    }
  }
  fdds::Topic* topic = participant.create_topic(a.topic, type_name, fdds::TOPIC_QOS_DEFAULT);
  fdds::Subscriber* subscriber = participant.create_subscriber(fdds::SUBSCRIBER_QOS_DEFAULT);
  fdds::DataReaderQos qos = fdds::DATAREADER_QOS_DEFAULT;
  qos.reliability().kind = fdds::BEST_EFFORT_RELIABILITY_QOS;
  qos.data_sharing().off();
  return topic != nullptr && subscriber != nullptr ? subscriber->create_datareader(topic, qos)
                                                   : nullptr;
}

/// Waits for the type, then reads one sample of it and prints it. Returns the exit status.
int readOneSample(fdds::DomainParticipant& participant, const Arguments& a, Discovered& found) {
  const Clock::time_point deadline = coop_dynamic_subscriber::deadlineOf(a);
  xtypes::TypeInformation type_information;
  std::string type_name;
  const fdds::DynamicType::_ref_type type =
      waitForType(found, a, deadline, type_information, type_name);
  if (!type) {
    return 1;
  }
  fdds::DataReader* reader = createReader(participant, a, type, type_information, type_name);
  if (reader == nullptr) {
    std::cerr << "dynamic_subscriber: cannot create a reader of type '" << type_name << "'\n";
    return 1;
  }
  fdds::DynamicData::_ref_type data = fdds::DynamicDataFactory::get_instance()->create_data(type);
  fdds::SampleInfo info;
  for (;;) {
    const auto left = deadline - Clock::now();
    if (left <= Clock::duration::zero() || !reader->wait_for_unread_message(fdds::Duration_t(
                                               std::chrono::duration<long double>(left).count()))) {
      std::cerr << "dynamic_subscriber: type '" << type_name << "' known, but no sample on '"
                << a.topic << "' within " << a.timeout_s << " s\n";
      return 1;
    }
    // The DynamicPubSubType's sample is the DynamicData reference itself.
    if (reader->take_next_sample(&data, &info) == fdds::RETCODE_OK && info.valid_data) {
      break;
    }
  }
  // printMember sets the 17 digits on each value's own stream.
  return coop_dynamic_subscriber::printSample(
      type_name, [&](std::ostream& out) { return printData(*data, type, "", out); });
}

}  // namespace

int main(int argc, char** argv) {
  // Fast DDS 3 has no TypeLookup switch: its client and server always run.
  return coop_dynamic_subscriber::run<Discovered, TypeListener>(
      argc, argv, coop_dynamic_subscriber::sharedMemoryQos(), readOneSample);
}
