// A subscriber that knows no generated code: it learns the type of one topic at run time, the way
// a generic DDS tool does, reads one sample as DynamicData and prints every field. It links only
// Fast DDS (never coop_idl), so the TypeObjects it decodes with can only come from the writer's
// participant.
//
//   dynamic_subscriber <domain> <topic> <timeout_s>
//
// The writer's discovery data carries its TypeInformation (type identifiers); the TypeLookup
// service client then asks the writer's participant for the TypeObjects.
//
// Output, on success (exit 0): "type <name>", then one line "<path> <value>" per leaf field in
// declaration order, arrays as path[i], doubles with 17 significant digits. Exit 1 when no
// type or no sample arrived in time (the reason on stderr), 2 on bad arguments.

#include <fastrtps/types/DynamicData.h>
#include <fastrtps/types/DynamicDataFactory.h>
#include <fastrtps/types/DynamicPubSubType.h>
#include <fastrtps/types/DynamicType.h>
#include <fastrtps/types/DynamicTypeMember.h>
#include <fastrtps/types/MemberDescriptor.h>
#include <fastrtps/types/TypeDescriptor.h>
#include <fastrtps/types/TypeObjectFactory.h>

#include <algorithm>
#include <chrono>
#include <condition_variable>
#include <cstdlib>
#include <fastdds/dds/domain/DomainParticipant.hpp>
#include <fastdds/dds/domain/DomainParticipantFactory.hpp>
#include <fastdds/dds/domain/DomainParticipantListener.hpp>
#include <fastdds/dds/subscriber/DataReader.hpp>
#include <fastdds/dds/subscriber/SampleInfo.hpp>
#include <fastdds/dds/subscriber/Subscriber.hpp>
#include <fastdds/dds/topic/Topic.hpp>
#include <functional>
#include <iomanip>
#include <iostream>
#include <map>
#include <memory>
#include <mutex>
#include <sstream>
#include <string>
#include <vector>

#include "dynamic_subscriber_common.hpp"

namespace {

namespace fdds = eprosima::fastdds::dds;
using coop_dynamic_subscriber::Arguments;
namespace types = eprosima::fastrtps::types;
using ReturnCode_t = eprosima::fastrtps::types::ReturnCode_t;

/// What the participant's listener learnt, handed to the main thread.
struct Discovered {
  std::mutex mutex;
  std::condition_variable changed;
  bool type_information_seen = false;
  types::DynamicType_ptr type;  // set once the type can be decoded
  std::string type_name;
  /// Asks again for the TypeObjects not yet received (called with `mutex` held).
  std::function<void()> ask_again;
};

/// The complete-type identifiers `id` refers to, directly or as the element of a plain array or
/// sequence: the TypeObjects that must be fetched to decode it.
void addReferencedTypes(const types::TypeIdentifier& id, std::vector<types::TypeIdentifier>& out) {
  switch (id._d()) {
    case types::EK_COMPLETE:
      out.push_back(id);
      break;
    case types::TI_PLAIN_ARRAY_SMALL:
      addReferencedTypes(*id.array_sdefn().element_identifier(), out);
      break;
    case types::TI_PLAIN_ARRAY_LARGE:
      addReferencedTypes(*id.array_ldefn().element_identifier(), out);
      break;
    case types::TI_PLAIN_SEQUENCE_SMALL:
      addReferencedTypes(*id.seq_sdefn().element_identifier(), out);
      break;
    case types::TI_PLAIN_SEQUENCE_LARGE:
      addReferencedTypes(*id.seq_ldefn().element_identifier(), out);
      break;
    default:
      break;  // a primitive or a string: described by the identifier itself
  }
}

/// The name a complete TypeObject gives its type, and the types its members refer to.
std::string describe(const types::TypeObject& object, std::vector<types::TypeIdentifier>& refs) {
  const types::CompleteTypeObject& c = object.complete();
  switch (c._d()) {
    case types::TK_STRUCTURE:
      for (const auto& member : c.struct_type().member_seq()) {
        addReferencedTypes(member.common().member_type_id(), refs);
      }
      return c.struct_type().header().detail().type_name();
    case types::TK_ENUM:
      return c.enumerated_type().header().detail().type_name();
    case types::TK_ALIAS:
      addReferencedTypes(c.alias_type().body().common().related_type(), refs);
      return c.alias_type().header().detail().type_name();
    default:
      return "";
  }
}

/// Learns the type of one topic as a generic tool does. From the writer's TypeInformation it
/// asks the writer's participant (its TypeLookup server) for the TypeObject of the type, then
/// for those of every type the received ones refer to, until none is missing, and builds the
/// DynamicType. Fast DDS 2.9's own register_remote_type does this too, but crashes on our
/// types, which nest structs two and more levels deep (docs/dynamic_types.md).
class TypeListener final : public fdds::DomainParticipantListener {
 public:
  TypeListener(std::string topic, Discovered& out) : topic_(std::move(topic)), out_(out) {
    out_.ask_again = [this] { askAgain(); };
  }

  void on_type_information_received(fdds::DomainParticipant* participant,
                                    const eprosima::fastrtps::string_255 topic_name,
                                    const eprosima::fastrtps::string_255 type_name,
                                    const types::TypeInformation& type_information) override {
    if (topic_name.to_string() != topic_) {
      return;
    }
    std::lock_guard<std::mutex> lock(out_.mutex);
    out_.type_information_seen = true;
    const types::TypeIdentifier& id = type_information.complete().typeid_with_size().type_id();
    if (started_ || id._d() != types::EK_COMPLETE) {
      return;
    }
    started_ = true;
    participant_ = participant;
    top_name_ = type_name.to_string();
    top_id_ = id;
    request({id});
  }

  // A reply of the TypeLookup service: one call per TypeObject it carries.
  void on_type_discovery(fdds::DomainParticipant*,
                         const eprosima::fastrtps::rtps::SampleIdentity& request_id,
                         const eprosima::fastrtps::string_255&,
                         const types::TypeIdentifier* identifier, const types::TypeObject* object,
                         types::DynamicType_ptr) override {
    std::lock_guard<std::mutex> lock(out_.mutex);
    if (identifier == nullptr || object == nullptr || out_.type != nullptr ||
        std::find(requests_.begin(), requests_.end(), request_id) == requests_.end()) {
      return;
    }
    received(*identifier, *object);
  }

 private:
  void request(const std::vector<types::TypeIdentifier>& ids) {
    types::TypeIdentifierSeq seq(ids.begin(), ids.end());
    for (const auto& id : ids) {
      asked_.push_back(id);
    }
    requests_.push_back(participant_->get_types(seq));
  }

  // A request sent before the TypeLookup endpoints of the two participants matched is lost
  // (they are volatile): the identifiers asked for and not received are asked for again.
  void askAgain() {
    if (!started_ || out_.type != nullptr) {
      return;
    }
    std::vector<types::TypeIdentifier> missing;
    for (const auto& id : asked_) {
      if (std::find(known_.begin(), known_.end(), id) == known_.end()) {
        missing.push_back(id);
      }
    }
    if (!missing.empty()) {
      types::TypeIdentifierSeq seq(missing.begin(), missing.end());
      requests_.push_back(participant_->get_types(seq));
    }
  }

  void received(const types::TypeIdentifier& id, const types::TypeObject& object) {
    if (std::find(known_.begin(), known_.end(), id) != known_.end()) {
      return;
    }
    std::vector<types::TypeIdentifier> refs;
    const std::string name = id == top_id_ ? top_name_ : describe(object, refs);
    if (id == top_id_) {
      describe(object, refs);
    }
    auto* factory = types::TypeObjectFactory::get_instance();
    factory->add_type_object(name, &id, &object);
    // Fast DDS 2.9 names an array member's type from the element's *minimal* identifier, which
    // only a process with the generated code has: without one it dereferences a null pointer
    // (TypeObjectFactory::get_array_identifier). An identifier of the minimal kind under the
    // element's name lets it form the name; decoding uses the complete TypeObjects only.
    // Not for the topic's own type: the reader's discovery data describes it from the factory.
    if (!(id == top_id_)) {
      types::TypeIdentifier name_only = id;
      name_only._d(types::EK_MINIMAL);
      factory->add_type_identifier(name, &name_only);
    }
    known_.push_back(id);
    std::vector<types::TypeIdentifier> missing;
    for (const auto& ref : refs) {
      if (std::find(asked_.begin(), asked_.end(), ref) == asked_.end() &&
          std::find(missing.begin(), missing.end(), ref) == missing.end()) {
        missing.push_back(ref);
      }
    }
    if (!missing.empty()) {
      request(missing);
    }
    if (known_.size() < asked_.size()) {
      return;  // replies still to come
    }
    const types::TypeIdentifier* top = factory->get_type_identifier(top_name_, true);
    types::DynamicType_ptr type =
        factory->build_dynamic_type(top_name_, top, factory->get_type_object(top));
    if (type != nullptr) {
      finish(top_name_, type);
    }
  }

  void finish(const std::string& name, const types::DynamicType_ptr& type) {
    out_.type = type;
    out_.type_name = name;
    out_.changed.notify_all();
  }

  std::string topic_;
  Discovered& out_;  // its mutex guards the members below too
  bool started_ = false;
  fdds::DomainParticipant* participant_ = nullptr;
  std::string top_name_;
  types::TypeIdentifier top_id_;
  std::vector<eprosima::fastrtps::rtps::SampleIdentity> requests_;
  std::vector<types::TypeIdentifier> asked_;  // requested, received or not
  std::vector<types::TypeIdentifier> known_;  // received and added to the factory
};

/// The shared-memory participant, with the TypeLookup client TypeListener asks through (Fast
/// DDS 2.9 runs it only when asked to).
fdds::DomainParticipantQos participantQos() {
  fdds::DomainParticipantQos qos = coop_dynamic_subscriber::sharedMemoryQos();
  qos.wire_protocol().builtin.typelookup_config.use_client = true;
  return qos;
}

/// Prints primitive `kind` member `id` of `data` (a struct or an array); false for a kind this
/// program does not decode.
bool printLeaf(types::DynamicData& data, types::MemberId id, types::TypeKind kind,
               std::ostream& out) {
  switch (kind) {
    case types::TK_BOOLEAN:
      out << (data.get_bool_value(id) ? 1 : 0);
      return true;
    case types::TK_BYTE:
      out << static_cast<unsigned>(data.get_byte_value(id));
      return true;
    case types::TK_INT16:
      out << data.get_int16_value(id);
      return true;
    case types::TK_UINT16:
      out << data.get_uint16_value(id);
      return true;
    case types::TK_INT32:
      out << data.get_int32_value(id);
      return true;
    case types::TK_UINT32:
      out << data.get_uint32_value(id);
      return true;
    case types::TK_INT64:
      out << data.get_int64_value(id);
      return true;
    case types::TK_UINT64:
      out << data.get_uint64_value(id);
      return true;
    case types::TK_FLOAT32:
      out << data.get_float32_value(id);
      return true;
    case types::TK_FLOAT64:
      out << data.get_float64_value(id);
      return true;
    case types::TK_CHAR8:
      out << data.get_char8_value(id);
      return true;
    case types::TK_STRING8:
      out << data.get_string_value(id);
      return true;
    case types::TK_ENUM:
      out << data.get_uint32_value(id);
      return true;
    default:
      return false;
  }
}

bool printData(types::DynamicData& data, const types::DynamicType_ptr& type,
               const std::string& path, std::ostream& out);

/// Member `id` of `data`, of type `type`, at `path`: a leaf line, or its own fields.
bool printMember(types::DynamicData& data, types::MemberId id, const types::DynamicType_ptr& type,
                 const std::string& path, std::ostream& out) {
  const types::TypeKind kind = type->get_kind();
  if (kind == types::TK_STRUCTURE || kind == types::TK_ARRAY) {
    types::DynamicData* child = data.loan_value(id);
    if (child == nullptr) {
      std::cerr << "dynamic_subscriber: cannot read member " << path << "\n";
      return false;
    }
    const bool ok = printData(*child, type, path, out);
    data.return_loaned_value(child);
    return ok;
  }
  out << path << ' ';
  if (!printLeaf(data, id, kind, out)) {
    std::cerr << "dynamic_subscriber: " << path << ": type kind " << static_cast<int>(kind)
              << " is not decoded\n";
    return false;
  }
  out << '\n';
  return true;
}

bool printData(types::DynamicData& data, const types::DynamicType_ptr& type,
               const std::string& path, std::ostream& out) {
  if (type->get_kind() == types::TK_ARRAY) {
    const types::DynamicType_ptr element = type->get_type_descriptor()->get_element_type();
    bool ok = true;
    for (uint32_t i = 0; i < type->get_total_bounds() && ok; ++i) {
      ok = printMember(data, i, element, path + "[" + std::to_string(i) + "]", out);
    }
    return ok;
  }
  std::map<types::MemberId, types::DynamicTypeMember*> members;
  type->get_all_members(members);
  bool ok = true;
  for (const auto& [id, member] : members) {
    types::MemberDescriptor descriptor;
    member->get_descriptor(&descriptor);
    const std::string name = path.empty() ? member->get_name() : path + "." + member->get_name();
    ok = ok && printMember(data, id, descriptor.get_type(), name, out);
  }
  return ok;
}

/// Waits for the type, then reads one sample of it and prints it. Returns the exit status.
int readOneSample(fdds::DomainParticipant& participant, const Arguments& a, Discovered& found) {
  using Clock = std::chrono::steady_clock;
  const Clock::time_point deadline = coop_dynamic_subscriber::deadlineOf(a);
  std::unique_lock<std::mutex> lock(found.mutex);
  const auto has_type = [&found] { return found.type != nullptr; };
  while (!has_type() && Clock::now() < deadline) {
    const Clock::time_point retry_at = std::min(
        deadline,
        Clock::now() + std::chrono::duration_cast<Clock::duration>(std::chrono::seconds(1)));
    if (!found.changed.wait_until(lock, retry_at, has_type) && found.ask_again) {
      found.ask_again();
    }
  }
  if (!has_type()) {
    std::cerr << "dynamic_subscriber: no type for topic '" << a.topic << "' within " << a.timeout_s
              << " s (type information "
              << (found.type_information_seen ? "received" : "never received") << ")\n";
    return 1;
  }
  const types::DynamicType_ptr type = found.type;
  const std::string type_name = found.type_name;
  lock.unlock();
  if (participant.find_type(type_name).empty()) {
    fdds::TypeSupport support(new types::DynamicPubSubType(type));
    support.register_type(&participant, type_name);
  }
  fdds::Topic* topic = participant.create_topic(a.topic, type_name, fdds::TOPIC_QOS_DEFAULT);
  fdds::Subscriber* subscriber = participant.create_subscriber(fdds::SUBSCRIBER_QOS_DEFAULT);
  fdds::DataReaderQos qos = fdds::DATAREADER_QOS_DEFAULT;
  qos.reliability().kind = fdds::BEST_EFFORT_RELIABILITY_QOS;  // matches either kind of writer
  qos.data_sharing().off();
  fdds::DataReader* reader = topic != nullptr && subscriber != nullptr
                                 ? subscriber->create_datareader(topic, qos)
                                 : nullptr;
  if (reader == nullptr) {
    std::cerr << "dynamic_subscriber: cannot create a reader of type '" << type_name << "'\n";
    return 1;
  }
  types::DynamicData_ptr data(types::DynamicDataFactory::get_instance()->create_data(type));
  fdds::SampleInfo info;
  for (;;) {
    const auto left = deadline - std::chrono::steady_clock::now();
    if (left <= std::chrono::steady_clock::duration::zero() ||
        !reader->wait_for_unread_message(
            eprosima::fastrtps::Duration_t(std::chrono::duration<double>(left).count()))) {
      std::cerr << "dynamic_subscriber: type '" << type_name << "' known, but no sample on '"
                << a.topic << "' within " << a.timeout_s << " s\n";
      return 1;
    }
    if (reader->take_next_sample(data.get(), &info) == ReturnCode_t::RETCODE_OK &&
        info.valid_data) {
      break;
    }
  }
  return coop_dynamic_subscriber::printSample(type_name, [&](std::ostream& out) {
    out << std::setprecision(17);  // doubles round-trip
    return printData(*data, type, "", out);
  });
}

}  // namespace

int main(int argc, char** argv) {
  return coop_dynamic_subscriber::run<Discovered, TypeListener>(argc, argv, participantQos(),
                                                                readOneSample);
}
