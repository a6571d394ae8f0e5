#include "coop/middleware/participant.hpp"

#include <fastdds/dds/domain/DomainParticipantFactory.hpp>

namespace coop::dds {

using ReturnCode_t = eprosima::fastrtps::types::ReturnCode_t;

Participant::Participant(int domain_id, const ProfileSelection& profiles)
    : profile_name_(profiles.name), profile_file_(profiles.file) {
  participant_ = fdds::DomainParticipantFactory::get_instance()->create_participant_with_profile(
      static_cast<fdds::DomainId_t>(domain_id), profiles.name);
  if (participant_ == nullptr) {
    throw ProfileError(profiles.file + ": profile '" + profiles.name +
                       "': Fast DDS could not create a participant from it (see its log above)");
  }
  createPublisherAndSubscriber();
}

Participant::Participant(int domain_id, const fdds::DomainParticipantQos& participant_qos,
                         const fdds::DataWriterQos& writer_qos,
                         const fdds::DataReaderQos& reader_qos)
    : writer_qos_(writer_qos), reader_qos_(reader_qos) {
  participant_ = fdds::DomainParticipantFactory::get_instance()->create_participant(
      static_cast<fdds::DomainId_t>(domain_id), participant_qos);
  if (participant_ == nullptr) {
    throw ProfileError("Fast DDS could not create a participant from the given QoS");
  }
  createPublisherAndSubscriber();
}

void Participant::createPublisherAndSubscriber() {
  publisher_ = participant_->create_publisher(fdds::PUBLISHER_QOS_DEFAULT);
  subscriber_ = participant_->create_subscriber(fdds::SUBSCRIBER_QOS_DEFAULT);
  if (publisher_ == nullptr || subscriber_ == nullptr) {
    throw ProfileError("Fast DDS could not create a publisher or subscriber");
  }
}

Participant::~Participant() {
  if (participant_ != nullptr) {
    participant_->delete_contained_entities();
    fdds::DomainParticipantFactory::get_instance()->delete_participant(participant_);
  }
}

fdds::Topic* Participant::topicFor(const std::string& name, fdds::TypeSupport type) {
  if (auto it = topics_.find(name); it != topics_.end()) {
    return it->second;
  }
  if (participant_->find_type(type.get_type_name()).empty()) {
    type.register_type(participant_);
  }
  fdds::Topic* topic =
      participant_->create_topic(name, type.get_type_name(), fdds::TOPIC_QOS_DEFAULT);
  check(topic != nullptr, "topic", name);
  topics_[name] = topic;
  return topic;
}

namespace {

std::string kindOf(const std::string& topic_name) {
  const std::size_t slash = topic_name.rfind('/');
  return slash == std::string::npos ? topic_name : topic_name.substr(slash + 1);
}

}  // namespace

std::string Participant::writerProfile(const std::string& topic_name) const {
  const std::string refined = profile_name_ + "." + kindOf(topic_name) + ".writer";
  fdds::DataWriterQos qos;
  return publisher_->get_datawriter_qos_from_profile(refined, qos) == ReturnCode_t::RETCODE_OK
             ? refined
             : profile_name_ + ".writer";
}

std::string Participant::readerProfile(const std::string& topic_name) const {
  const std::string refined = profile_name_ + "." + kindOf(topic_name) + ".reader";
  fdds::DataReaderQos qos;
  return subscriber_->get_datareader_qos_from_profile(refined, qos) == ReturnCode_t::RETCODE_OK
             ? refined
             : profile_name_ + ".reader";
}

void Participant::check(bool ok, const char* what, const std::string& topic) const {
  if (!ok) {
    const std::string where = profile_name_.empty()
                                  ? std::string("explicit QoS")
                                  : profile_file_ + ": profile '" + profile_name_ + "'";
    throw ProfileError(where + ": Fast DDS could not create the " + what + " of topic '" + topic +
                       "' (see its log above)");
  }
}

}  // namespace coop::dds
