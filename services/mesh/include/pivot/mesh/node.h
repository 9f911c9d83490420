#pragma once
// A process's DDS presence: one participant, one publisher, one subscriber, and every topic,
// writer and reader the process uses, created here and torn down here in reverse order
// (the Fast DDS examples' discipline: no entity outlives its factory).
//
// Writers and readers are created from the named XML profiles of profiles.h, so QoS lives in
// deploy/profiles/*.xml, not in code. Type information is never put into discovery
// (auto_fill_type_information(false)): Cyclone DDS 0.10 rejects it from Fast DDS 2.9.

#include <atomic>
#include <chrono>
#include <cstdint>
#include <functional>
#include <map>
#include <memory>
#include <mutex>
#include <string>
#include <string_view>
#include <thread>
#include <vector>

#include <fastdds/dds/core/status/SubscriptionMatchedStatus.hpp>
#include <fastdds/dds/domain/DomainParticipant.hpp>
#include <fastdds/dds/publisher/DataWriter.hpp>
#include <fastdds/dds/publisher/Publisher.hpp>
#include <fastdds/dds/subscriber/DataReader.hpp>
#include <fastdds/dds/subscriber/DataReaderListener.hpp>
#include <fastdds/dds/subscriber/SampleInfo.hpp>
#include <fastdds/dds/subscriber/Subscriber.hpp>
#include <fastdds/dds/topic/TopicDataType.hpp>
#include <fastdds/dds/topic/TypeSupport.hpp>

#include "pivot/mesh/errors.h"

namespace pivot::mesh {

/// A writer or reader seen in discovery, local or remote.
struct DiscoveredEndpoint {
  std::string topic;
  std::string type_name;
  bool is_writer = false;
  bool keyed = false;
  bool alive = true;        ///< false when the endpoint was removed or its participant lost
  std::string guid;         ///< endpoint GUID as text, unique per endpoint
};

/// Metadata of a received sample.
struct SampleMeta {
  int64_t source_timestamp_ns = 0;     ///< writer's clock when written
  int64_t reception_timestamp_ns = 0;  ///< this host's clock when received
  std::string_view publisher_guid;     ///< valid only during the callback
};

/// Topics every robot shares (pivot/mesh/*: heartbeats): in the default partition whatever
/// the Node's robot.
bool IsMeshWideTopic(const std::string& topic);

/// Wall-clock now in nanoseconds since the Unix epoch (the recorder's log time).
int64_t WallClockNs();

/// Blocks until every matched reliable reader acknowledged all samples of `writer` (or
/// timeout); call before tearing a writer down so its last samples are not lost.
/// Not for loop threads.
bool WaitForAcknowledgments(eprosima::fastdds::dds::DataWriter* writer,
                            std::chrono::milliseconds timeout);

class Node;

/// What every writer offers besides Write(). Owned by its Node.
class WriterBase {
 public:
  /// Number of matched readers right now.
  int MatchedReaders() const;
  /// Polls until at least `n` readers match or `timeout` passes; true if matched.
  bool WaitForReaders(int n, std::chrono::milliseconds timeout) const;
  bool WaitForAcknowledgments(std::chrono::milliseconds timeout) const {
    return pivot::mesh::WaitForAcknowledgments(writer_, timeout);
  }
  eprosima::fastdds::dds::DataWriter* dds() const { return writer_; }

 protected:
  explicit WriterBase(eprosima::fastdds::dds::DataWriter* w) : writer_(w) {}
  eprosima::fastdds::dds::DataWriter* writer_;
};

/// Typed writer over a generated fastddsgen type.
template <class PubSubT>
class Writer : public WriterBase {
 public:
  using Msg = typename PubSubT::type;
  /// Non-blocking for the profiles the project uses (KEEP_LAST); false on a DDS error.
  bool Write(const Msg& sample) { return writer_->write(const_cast<Msg*>(&sample)); }

 private:
  friend class Node;
  explicit Writer(eprosima::fastdds::dds::DataWriter* w) : WriterBase(w) {}
};

/// Events a reader reports besides data; all optional. Called on DDS threads.
struct ReaderEvents {
  std::function<void(int alive_writers)> on_liveliness_changed;
  std::function<void()> on_deadline_missed;
  std::function<void(int matched_writers)> on_matched;
  /// Samples DDS knows were lost before reaching this reader (reliable gaps, overwrites).
  std::function<void(int newly_lost)> on_sample_lost;
};

class ReaderBase : public eprosima::fastdds::dds::DataReaderListener {
 public:
  ~ReaderBase() override = default;
  int MatchedWriters() const;
  bool WaitForWriters(int n, std::chrono::milliseconds timeout) const;
  eprosima::fastdds::dds::DataReader* dds() const { return reader_; }

 protected:
  void on_liveliness_changed(eprosima::fastdds::dds::DataReader*,
                             const eprosima::fastdds::dds::LivelinessChangedStatus& s) override;
  void on_requested_deadline_missed(
      eprosima::fastdds::dds::DataReader*,
      const eprosima::fastdds::dds::RequestedDeadlineMissedStatus&) override;
  void on_subscription_matched(eprosima::fastdds::dds::DataReader*,
                               const eprosima::fastdds::dds::SubscriptionMatchedStatus& s) override;
  void on_sample_lost(eprosima::fastdds::dds::DataReader*,
                      const eprosima::fastdds::dds::SampleLostStatus& s) override;
  static SampleMeta MetaOf(const eprosima::fastdds::dds::SampleInfo& info, std::string* guid);

  friend class Node;
  eprosima::fastdds::dds::DataReader* reader_ = nullptr;
  ReaderEvents events_;
};

/// Typed reader. If a callback is given it is called on the DDS listener thread for every
/// valid sample; otherwise samples are taken with Take(). The reader, and so its callback,
/// lives until its Node is destroyed: whatever the callback captures must outlive the Node
/// (declare it before the Node, or share it with the callback as HealthMonitor does).
template <class PubSubT>
class Reader : public ReaderBase {
 public:
  using Msg = typename PubSubT::type;
  using Callback = std::function<void(const Msg&, const SampleMeta&)>;

  /// Takes the next unread sample if there is one (never waits).
  bool Take(Msg* out) {
    eprosima::fastdds::dds::SampleInfo info;
    while (reader_->take_next_sample(out, &info) == eprosima::fastrtps::types::ReturnCode_t::RETCODE_OK) {
      if (info.valid_data) return true;
    }
    return false;
  }

 private:
  friend class Node;
  explicit Reader(Callback cb) : callback_(std::move(cb)) {}
  void on_data_available(eprosima::fastdds::dds::DataReader* reader) override {
    if (!callback_) return;
    eprosima::fastdds::dds::SampleInfo info;
    while (reader->take_next_sample(&sample_, &info) ==
           eprosima::fastrtps::types::ReturnCode_t::RETCODE_OK) {
      if (!info.valid_data) continue;
      std::string guid;
      callback_(sample_, MetaOf(info, &guid));
    }
  }
  Callback callback_;
  Msg sample_;  // reused: no allocation per sample for bounded types
};

/// Serialized CDR bytes of any type, encapsulation header included, exactly as on the wire.
struct RawSample {
  std::vector<uint8_t> bytes;
};

/// Computes the 16-byte RTPS key hash of a serialized keyed sample (for RawWriter of keyed
/// types). Returns false if the payload cannot be decoded.
using KeyHashFn = std::function<bool(const uint8_t* cdr, size_t size, uint8_t hash[16])>;

/// Description of a type handled as raw bytes (recorder, echo, replay).
struct RawTypeInfo {
  std::string type_name;   ///< DDS type name, e.g. "pivot::robot::RobotState"
  bool keyed = false;      ///< must match the topic's kind or endpoints never match
  uint32_t max_size = 64 * 1024;
  KeyHashFn key_hash;      ///< needed to write keyed raw samples
};

class RawReader : public ReaderBase {
 public:
  using Callback = std::function<void(const RawSample&, const SampleMeta&)>;

 private:
  friend class Node;
  explicit RawReader(Callback cb) : callback_(std::move(cb)) {}
  void on_data_available(eprosima::fastdds::dds::DataReader* reader) override;
  Callback callback_;
  RawSample sample_;
};

class RawWriter : public WriterBase {
 public:
  bool Write(const RawSample& sample) { return writer_->write(const_cast<RawSample*>(&sample)); }

 private:
  friend class Node;
  explicit RawWriter(eprosima::fastdds::dds::DataWriter* w) : WriterBase(w) {}
};

class Node {
 public:
  struct Options {
    std::string name = "pivot";   ///< participant name, shows in discovery tools
    int domain = 0;               ///< resolved domain id (ResolveDomain)
    /// Robot name (ResolveRobot): "" = the default partition. Otherwise every topic of this
    /// Node lives in the DDS partition of that name, except the mesh-wide ones
    /// (IsMeshWideTopic), which stay in the default partition so that one `pivot status`
    /// sees every process of the domain.
    std::string robot;
    std::string profile_path;     ///< XML profile file (ResolveProfilePath)
    std::string participant_profile = "pivot.participant";
    /// Called for every endpoint discovered or lost on the domain, local ones included.
    std::function<void(const DiscoveredEndpoint&)> on_discovery;

    /// Options for `name` on `domain` with the default profile file (tools, benchmarks).
    static Options For(const std::string& name, int domain);
  };

  /// Loads the profile file and creates participant, publisher and subscriber.
  /// Throws MeshError if any of that fails.
  explicit Node(const Options& options);
  ~Node();
  Node(const Node&) = delete;
  Node& operator=(const Node&) = delete;

  template <class PubSubT>
  Writer<PubSubT>& CreateWriter(const std::string& topic, const std::string& profile) {
    auto* topic_ptr = GetTopic<PubSubT>(topic);
    auto* w = MakeWriter(topic_ptr, topic, profile);
    auto handle = std::unique_ptr<Writer<PubSubT>>(new Writer<PubSubT>(w));
    auto& ref = *handle;
    typed_writers_.push_back(std::shared_ptr<void>(handle.release(), [](void* p) {
      delete static_cast<Writer<PubSubT>*>(p);
    }));
    return ref;
  }

  template <class PubSubT>
  Reader<PubSubT>& CreateReader(const std::string& topic, const std::string& profile,
                                typename Reader<PubSubT>::Callback callback = nullptr,
                                ReaderEvents events = {}) {
    auto* topic_ptr = GetTopic<PubSubT>(topic);
    auto reader = std::unique_ptr<Reader<PubSubT>>(new Reader<PubSubT>(std::move(callback)));
    reader->events_ = std::move(events);
    auto& ref = *reader;
    AttachReader(std::move(reader), topic_ptr, topic, profile);
    return ref;
  }

  /// Raw (bytes-only) endpoints for tools that handle any type. A type used typed in this
  /// Node cannot also be used raw in it (MeshError): use a second Node.
  RawReader& CreateRawReader(const std::string& topic, const RawTypeInfo& type,
                             const std::string& profile, RawReader::Callback callback,
                             ReaderEvents events = {});
  RawWriter& CreateRawWriter(const std::string& topic, const RawTypeInfo& type,
                             const std::string& profile);

  const Options& options() const { return options_; }
  eprosima::fastdds::dds::DomainParticipant* participant() const { return participant_; }

 private:
  class DiscoveryListener;

  template <class PubSubT>
  eprosima::fastdds::dds::Topic* GetTopic(const std::string& topic) {
    const std::string type_name = PubSubT().getName();
    if (!HasType(type_name)) RegisterType(new PubSubT());
    return FindOrCreateTopic(topic, type_name);
  }
  bool HasType(const std::string& type_name) const;
  void RegisterType(eprosima::fastdds::dds::TopicDataType* type);
  void EnsureRawType(const RawTypeInfo& type);
  eprosima::fastdds::dds::Topic* FindOrCreateTopic(const std::string& topic,
                                                    const std::string& type_name);
  eprosima::fastdds::dds::DataWriter* MakeWriter(eprosima::fastdds::dds::Topic* topic,
                                                 const std::string& topic_name,
                                                 const std::string& profile);
  void AttachReader(std::unique_ptr<ReaderBase> reader, eprosima::fastdds::dds::Topic* topic,
                    const std::string& topic_name, const std::string& profile);

  Options options_;
  std::unique_ptr<DiscoveryListener> discovery_;
  eprosima::fastdds::dds::DomainParticipant* participant_ = nullptr;
  eprosima::fastdds::dds::Publisher* publisher_ = nullptr;    // the robot's partition
  eprosima::fastdds::dds::Subscriber* subscriber_ = nullptr;
  // Default partition, for mesh-wide topics; the same objects as above for an unnamed robot.
  eprosima::fastdds::dds::Publisher* mesh_publisher_ = nullptr;
  eprosima::fastdds::dds::Subscriber* mesh_subscriber_ = nullptr;
  std::map<std::string, eprosima::fastdds::dds::Topic*> topics_;
  std::vector<eprosima::fastdds::dds::DataWriter*> writers_;
  std::vector<std::shared_ptr<void>> typed_writers_;
  std::vector<std::unique_ptr<RawWriter>> raw_writers_;
  std::vector<std::unique_ptr<ReaderBase>> readers_;
  mutable std::mutex mutex_;
};

}  // namespace pivot::mesh
