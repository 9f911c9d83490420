#include "pivot/mesh/node.h"

#include <cstring>
#include <sstream>

#include <fastdds/dds/domain/DomainParticipantFactory.hpp>
#include <fastdds/dds/domain/DomainParticipantListener.hpp>
#include <fastdds/dds/domain/qos/DomainParticipantQos.hpp>
#include <fastdds/dds/topic/Topic.hpp>
#include <fastdds/rtps/common/SerializedPayload.h>
#include <fastdds/rtps/reader/ReaderDiscoveryInfo.h>
#include <fastdds/rtps/writer/WriterDiscoveryInfo.h>

#include "pivot/mesh/domain.h"
#include "pivot/mesh/profiles.h"

namespace pivot::mesh {

namespace dds = eprosima::fastdds::dds;
namespace rtps = eprosima::fastrtps::rtps;
using eprosima::fastrtps::types::ReturnCode_t;

bool IsMeshWideTopic(const std::string& topic) { return topic.rfind("pivot/mesh/", 0) == 0; }

int64_t WallClockNs() {
  return std::chrono::duration_cast<std::chrono::nanoseconds>(
             std::chrono::system_clock::now().time_since_epoch())
      .count();
}

namespace {

std::string GuidText(const rtps::GUID_t& guid) {
  std::ostringstream out;
  out << guid;
  return out.str();
}

int64_t TimeNs(const eprosima::fastrtps::rtps::Time_t& t) {
  return static_cast<int64_t>(t.seconds()) * 1000000000LL + t.nanosec();
}

// Carries RawSample bytes through Fast DDS unchanged. The payload Fast DDS hands over
// already holds the encapsulation header, so the bytes are exactly what a typed writer sent.
class RawPubSubType : public dds::TopicDataType {
 public:
  explicit RawPubSubType(const RawTypeInfo& info) : key_hash_(info.key_hash) {
    setName(info.type_name.c_str());
    m_typeSize = info.max_size;
    m_isGetKeyDefined = info.keyed;
    auto_fill_type_information(false);
    auto_fill_type_object(false);
  }
  bool serialize(void* data, rtps::SerializedPayload_t* payload) override {
    const auto* sample = static_cast<RawSample*>(data);
    if (sample->bytes.size() < 4 || sample->bytes.size() > payload->max_size) return false;
    std::memcpy(payload->data, sample->bytes.data(), sample->bytes.size());
    payload->length = static_cast<uint32_t>(sample->bytes.size());
    payload->encapsulation = sample->bytes[1] == 0x01 ? CDR_LE : CDR_BE;
    return true;
  }
  bool deserialize(rtps::SerializedPayload_t* payload, void* data) override {
    auto* sample = static_cast<RawSample*>(data);
    sample->bytes.assign(payload->data, payload->data + payload->length);
    return true;
  }
  std::function<uint32_t()> getSerializedSizeProvider(void* data) override {
    return [data]() { return static_cast<uint32_t>(static_cast<RawSample*>(data)->bytes.size()); };
  }
  void* createData() override { return new RawSample(); }
  void deleteData(void* data) override { delete static_cast<RawSample*>(data); }
  bool getKey(void* data, rtps::InstanceHandle_t* handle, bool /*force_md5*/) override {
    if (!m_isGetKeyDefined) return false;
    if (!key_hash_) return false;
    const auto* sample = static_cast<RawSample*>(data);
    return key_hash_(sample->bytes.data(), sample->bytes.size(), handle->value);
  }

 private:
  KeyHashFn key_hash_;
};

}  // namespace

class Node::DiscoveryListener : public dds::DomainParticipantListener {
 public:
  explicit DiscoveryListener(std::function<void(const DiscoveredEndpoint&)> cb)
      : callback_(std::move(cb)) {}
  void on_publisher_discovery(dds::DomainParticipant*, rtps::WriterDiscoveryInfo&& info) override {
    if (!callback_) return;
    DiscoveredEndpoint e;
    e.topic = info.info.topicName().to_string();
    e.type_name = info.info.typeName().to_string();
    e.is_writer = true;
    e.keyed = info.info.topicKind() == rtps::WITH_KEY;
    e.alive = info.status != rtps::WriterDiscoveryInfo::REMOVED_WRITER;
    e.guid = GuidText(info.info.guid());
    callback_(e);
  }
  void on_subscriber_discovery(dds::DomainParticipant*, rtps::ReaderDiscoveryInfo&& info) override {
    if (!callback_) return;
    DiscoveredEndpoint e;
    e.topic = info.info.topicName().to_string();
    e.type_name = info.info.typeName().to_string();
    e.is_writer = false;
    e.keyed = info.info.topicKind() == rtps::WITH_KEY;
    e.alive = info.status != rtps::ReaderDiscoveryInfo::REMOVED_READER;
    e.guid = GuidText(info.info.guid());
    callback_(e);
  }

 private:
  std::function<void(const DiscoveredEndpoint&)> callback_;
};

Node::Node(const Options& options) : options_(options) {
  LoadProfiles(options_.profile_path);
  auto* factory = dds::DomainParticipantFactory::get_instance();
  dds::DomainParticipantQos qos;
  if (factory->get_participant_qos_from_profile(options_.participant_profile, qos) !=
      ReturnCode_t::RETCODE_OK) {
    throw MeshError(options_.profile_path + ":0: no participant profile named '" +
                    options_.participant_profile + "'");
  }
  qos.name(options_.name);
  discovery_ = std::make_unique<DiscoveryListener>(options_.on_discovery);
  participant_ = factory->create_participant(options_.domain, qos, discovery_.get(),
                                             dds::StatusMask::none());
  if (participant_ == nullptr) {
    throw MeshError("could not create a DDS participant on domain " +
                    std::to_string(options_.domain));
  }
  mesh_publisher_ = participant_->create_publisher(dds::PUBLISHER_QOS_DEFAULT);
  mesh_subscriber_ = participant_->create_subscriber(dds::SUBSCRIBER_QOS_DEFAULT);
  if (mesh_publisher_ == nullptr || mesh_subscriber_ == nullptr) {
    throw MeshError("could not create DDS publisher/subscriber");
  }
  publisher_ = mesh_publisher_;
  subscriber_ = mesh_subscriber_;
  if (!options_.robot.empty()) {
    ValidateRobotName(options_.robot, "robot");
    dds::PublisherQos pub_qos = dds::PUBLISHER_QOS_DEFAULT;
    pub_qos.partition().push_back(options_.robot.c_str());
    dds::SubscriberQos sub_qos = dds::SUBSCRIBER_QOS_DEFAULT;
    sub_qos.partition().push_back(options_.robot.c_str());
    publisher_ = participant_->create_publisher(pub_qos);
    subscriber_ = participant_->create_subscriber(sub_qos);
    if (publisher_ == nullptr || subscriber_ == nullptr) {
      throw MeshError("could not create the DDS publisher/subscriber of robot '" + options_.robot + "'");
    }
  }
}

Node::~Node() {
  if (participant_ == nullptr) return;
  // Readers first so no listener runs while the rest is torn down.
  for (auto& reader : readers_) {
    reader->dds()->set_listener(nullptr);
    const bool mesh_wide = IsMeshWideTopic(reader->dds()->get_topicdescription()->get_name());
    (mesh_wide ? mesh_subscriber_ : subscriber_)->delete_datareader(reader->dds());
  }
  readers_.clear();
  for (auto* w : writers_) {
    (IsMeshWideTopic(w->get_topic()->get_name()) ? mesh_publisher_ : publisher_)->delete_datawriter(w);
  }
  writers_.clear();
  typed_writers_.clear();
  raw_writers_.clear();
  if (publisher_ != mesh_publisher_) participant_->delete_publisher(publisher_);
  if (subscriber_ != mesh_subscriber_) participant_->delete_subscriber(subscriber_);
  participant_->delete_publisher(mesh_publisher_);
  participant_->delete_subscriber(mesh_subscriber_);
  for (auto& [name, topic] : topics_) participant_->delete_topic(topic);
  topics_.clear();
  participant_->set_listener(nullptr);
  dds::DomainParticipantFactory::get_instance()->delete_participant(participant_);
  participant_ = nullptr;
}

bool Node::HasType(const std::string& type_name) const {
  return participant_->find_type(type_name).get() != nullptr;
}

void Node::RegisterType(dds::TopicDataType* type) {
  type->auto_fill_type_information(false);
  type->auto_fill_type_object(false);
  dds::TypeSupport support(type);
  if (support.register_type(participant_) != ReturnCode_t::RETCODE_OK) {
    throw MeshError("could not register DDS type " + support.get_type_name());
  }
}

// A participant knows a type by name only once: raw and typed handling of the same type
// cannot share a participant (the typed serializer would be handed a RawSample).
void Node::EnsureRawType(const RawTypeInfo& type) {
  auto existing = participant_->find_type(type.type_name);
  if (existing.get() == nullptr) {
    RegisterType(new RawPubSubType(type));
  } else if (dynamic_cast<RawPubSubType*>(existing.get()) == nullptr) {
    throw MeshError("type " + type.type_name +
                    " is already used typed in this process; raw access needs its own Node");
  }
}

dds::Topic* Node::FindOrCreateTopic(const std::string& topic, const std::string& type_name) {
  std::lock_guard<std::mutex> lock(mutex_);
  if (auto it = topics_.find(topic); it != topics_.end()) {
    if (it->second->get_type_name() != type_name) {
      throw MeshError("topic " + topic + " already has type " + it->second->get_type_name() +
                      ", cannot use it with " + type_name);
    }
    return it->second;
  }
  auto* t = participant_->create_topic(topic, type_name, dds::TOPIC_QOS_DEFAULT);
  if (t == nullptr) throw MeshError("could not create topic " + topic);
  topics_[topic] = t;
  return t;
}

dds::DataWriter* Node::MakeWriter(dds::Topic* topic, const std::string& topic_name,
                                  const std::string& profile) {
  auto* publisher = IsMeshWideTopic(topic_name) ? mesh_publisher_ : publisher_;
  auto* w = publisher->create_datawriter_with_profile(topic, profile);
  if (w == nullptr) {
    throw MeshError("could not create a writer on " + topic_name + " with profile '" + profile +
                    "' (is the profile in " + options_.profile_path + "?)");
  }
  std::lock_guard<std::mutex> lock(mutex_);
  writers_.push_back(w);
  return w;
}

void Node::AttachReader(std::unique_ptr<ReaderBase> reader, dds::Topic* topic,
                        const std::string& topic_name, const std::string& profile) {
  auto* subscriber = IsMeshWideTopic(topic_name) ? mesh_subscriber_ : subscriber_;
  auto* r = subscriber->create_datareader_with_profile(topic, profile, reader.get(),
                                                       dds::StatusMask::all());
  if (r == nullptr) {
    throw MeshError("could not create a reader on " + topic_name + " with profile '" + profile +
                    "' (is the profile in " + options_.profile_path + "?)");
  }
  reader->reader_ = r;
  std::lock_guard<std::mutex> lock(mutex_);
  readers_.push_back(std::move(reader));
}

RawReader& Node::CreateRawReader(const std::string& topic, const RawTypeInfo& type,
                                 const std::string& profile, RawReader::Callback callback,
                                 ReaderEvents events) {
  EnsureRawType(type);
  auto* t = FindOrCreateTopic(topic, type.type_name);
  auto reader = std::unique_ptr<RawReader>(new RawReader(std::move(callback)));
  reader->events_ = std::move(events);
  auto& ref = *reader;
  AttachReader(std::move(reader), t, topic, profile);
  return ref;
}

RawWriter& Node::CreateRawWriter(const std::string& topic, const RawTypeInfo& type,
                                 const std::string& profile) {
  if (type.keyed && !type.key_hash) {
    throw MeshError("raw writer on keyed topic " + topic + " needs a key hash function");
  }
  EnsureRawType(type);
  auto* t = FindOrCreateTopic(topic, type.type_name);
  auto* w = MakeWriter(t, topic, profile);
  raw_writers_.push_back(std::unique_ptr<RawWriter>(new RawWriter(w)));
  return *raw_writers_.back();
}

int ReaderBase::MatchedWriters() const {
  dds::SubscriptionMatchedStatus status;
  reader_->get_subscription_matched_status(status);
  return status.current_count;
}

bool ReaderBase::WaitForWriters(int n, std::chrono::milliseconds timeout) const {
  const auto deadline = std::chrono::steady_clock::now() + timeout;
  while (MatchedWriters() < n) {
    if (std::chrono::steady_clock::now() > deadline) return false;
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  return true;
}

void ReaderBase::on_liveliness_changed(dds::DataReader*, const dds::LivelinessChangedStatus& s) {
  if (events_.on_liveliness_changed) events_.on_liveliness_changed(s.alive_count);
}

void ReaderBase::on_requested_deadline_missed(dds::DataReader*,
                                              const dds::RequestedDeadlineMissedStatus&) {
  if (events_.on_deadline_missed) events_.on_deadline_missed();
}

void ReaderBase::on_subscription_matched(dds::DataReader*,
                                         const dds::SubscriptionMatchedStatus& s) {
  if (events_.on_matched) events_.on_matched(s.current_count);
}

void ReaderBase::on_sample_lost(dds::DataReader*, const dds::SampleLostStatus& s) {
  if (events_.on_sample_lost) events_.on_sample_lost(s.total_count_change);
}

SampleMeta ReaderBase::MetaOf(const dds::SampleInfo& info, std::string* guid) {
  SampleMeta meta;
  meta.source_timestamp_ns = TimeNs(info.source_timestamp);
  meta.reception_timestamp_ns = TimeNs(info.reception_timestamp);
  *guid = GuidText(info.sample_identity.writer_guid());
  meta.publisher_guid = *guid;
  return meta;
}

void RawReader::on_data_available(dds::DataReader* reader) {
  dds::SampleInfo info;
  while (reader->take_next_sample(&sample_, &info) == ReturnCode_t::RETCODE_OK) {
    if (!info.valid_data) continue;
    std::string guid;
    if (callback_) callback_(sample_, MetaOf(info, &guid));
  }
}

}  // namespace pivot::mesh

namespace pivot::mesh {

bool WaitForAcknowledgments(dds::DataWriter* writer, std::chrono::milliseconds timeout) {
  eprosima::fastrtps::Duration_t t(static_cast<int32_t>(timeout.count() / 1000),
                                   static_cast<uint32_t>((timeout.count() % 1000) * 1000000));
  return writer->wait_for_acknowledgments(t) == ReturnCode_t::RETCODE_OK;
}

int WriterBase::MatchedReaders() const {
  dds::PublicationMatchedStatus status;
  writer_->get_publication_matched_status(status);
  return status.current_count;
}

bool WriterBase::WaitForReaders(int n, std::chrono::milliseconds timeout) const {
  const auto deadline = std::chrono::steady_clock::now() + timeout;
  while (MatchedReaders() < n) {
    if (std::chrono::steady_clock::now() > deadline) return false;
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  return true;
}

Node::Options Node::Options::For(const std::string& name, int domain) {
  Options o;
  o.name = name;
  o.domain = domain;
  o.profile_path = ResolveProfilePath("");
  return o;
}

}  // namespace pivot::mesh
