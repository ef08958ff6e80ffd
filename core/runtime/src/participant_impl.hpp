#pragma once
// Participant::Impl and the Fast DDS helpers its parts share (participant.cpp: the participant's
// life and queries; participant_transport.cpp: its construction, transports and discovery;
// participant_endpoints.cpp: the writers and readers). Nothing outside core/runtime/src includes
// it: the one place that speaks Fast DDS (with wire_types.cpp for the type support).
#include "fusion/runtime/participant.hpp"

#include "fusion/runtime/domain.hpp"

#include <arpa/inet.h>
#include <dirent.h>
#include <sys/stat.h>
#include <unistd.h>

#include <fastdds/rtps/attributes/ServerAttributes.h>
#include <fastdds/rtps/transport/TransportInterface.h>
#include <fastdds/rtps/transport/UDPv4TransportDescriptor.h>
#include <fastdds/rtps/transport/shared_mem/SharedMemTransportDescriptor.h>
#include <fastrtps/utils/IPLocator.h>
#include <algorithm>
#include <atomic>
#include <cstring>
#include <fastdds/dds/domain/DomainParticipant.hpp>
#include <fastdds/dds/domain/DomainParticipantFactory.hpp>
#include <fastdds/dds/domain/DomainParticipantListener.hpp>
#include <fastdds/dds/publisher/DataWriter.hpp>
#include <fastdds/dds/publisher/DataWriterListener.hpp>
#include <fastdds/dds/publisher/Publisher.hpp>
#include <fastdds/dds/subscriber/DataReader.hpp>
#include <fastdds/dds/subscriber/DataReaderListener.hpp>
#include <fastdds/dds/subscriber/SampleInfo.hpp>
#include <fastdds/dds/subscriber/Subscriber.hpp>
#include <fastdds/dds/topic/Topic.hpp>
#include <fastdds/dds/topic/TypeSupport.hpp>
#include <map>
#include <memory>
#include <mutex>
#include <random>
#include <set>
#include <sstream>
#include <thread>

#include "fusion/runtime/security.hpp"
#include "thread_id_cache.hpp"
#include "wire_support.hpp"

namespace fusion::runtime {

namespace fdds = eprosima::fastdds::dds;
namespace frtps = eprosima::fastdds::rtps;
using eprosima::fastrtps::Duration_t;
using eprosima::fastrtps::rtps::IPLocator;
using eprosima::fastrtps::rtps::Locator_t;

namespace participant_detail {

// Types whose declared maximum serialized size is above this get payloads of the size each
// sample takes (reused), not preallocated at that maximum: a 2 MB payload per history slot cost
// the 1 kHz replay a quarter of its speed in allocations.
constexpr uint32_t kLargeType = 256 * 1024;

inline Guid toGuid(const eprosima::fastrtps::rtps::GUID_t& g) {
  Guid out{};
  std::memcpy(out.data(), g.guidPrefix.value, 12);
  std::memcpy(out.data() + 12, g.entityId.value, 4);
  return out;
}

inline Duration_t toDuration(int64_t ns) {
  if (ns <= 0) return eprosima::fastrtps::c_TimeInfinite;
  return Duration_t(static_cast<int32_t>(ns / 1000000000), static_cast<uint32_t>(ns % 1000000000));
}

template <typename Q>
void applyCommon(Q& q, const QosSettings& s) {
  q.reliability().kind =
      s.reliable ? fdds::RELIABLE_RELIABILITY_QOS : fdds::BEST_EFFORT_RELIABILITY_QOS;
  q.durability().kind =
      s.transient_local ? fdds::TRANSIENT_LOCAL_DURABILITY_QOS : fdds::VOLATILE_DURABILITY_QOS;
  q.history().kind = fdds::KEEP_LAST_HISTORY_QOS;
  q.history().depth = s.history_depth;
  q.deadline().period = toDuration(s.deadline_ns);
  q.liveliness().kind = fdds::AUTOMATIC_LIVELINESS_QOS;
  q.liveliness().lease_duration = toDuration(s.liveliness_lease_ns);
  if (s.liveliness_lease_ns > 0)
    q.liveliness().announcement_period = toDuration(s.liveliness_lease_ns / 3);
}

// A reader of this participant as its writers see it (in-process delivery,
// participant_endpoints.cpp): `deliver` hands it a sample without a serialized payload. `direct` is
// false for a reader that must take every sample through DDS (transient local, or with a deadline
// to be fed).
struct LocalReader {
  std::mutex mutex;  // held while delivering; the reader closes it before it goes
  bool open = true;
  bool direct = true;  // set before it is registered, constant afterwards
  std::function<void(SampleHandle)> deliver;
  void operator()(const SampleHandle& s) {
    std::lock_guard<std::mutex> lock(mutex);
    if (open) deliver(s);
  }
};

// Samples within one process need no serialization, no DDS history and no take: a writer hands
// each reader of its own participant a copy (one for all of them, shared and const) and writes to
// DDS only when a reader elsewhere (another process, or one that must take through DDS) is
// matched. Not with a deadline: DDS counts it by its own writes and takes.
inline bool directInProcess(const QosSettings& q) {
  return q.deadline_ns == 0;
}

}  // namespace participant_detail

struct Participant::Impl : public fdds::DomainParticipantListener {
  fdds::DomainParticipant* participant = nullptr;
  fdds::Publisher* publisher = nullptr;
  fdds::Subscriber* subscriber = nullptr;
  std::mutex mutex;
  std::map<std::string, fdds::Topic*> topics;
  std::map<std::string, fdds::TypeSupport> types;
  std::function<void(const DiscoveredEndpoint&)> discovery;
  std::mutex discovery_mutex;

  fdds::Topic* topic(const std::string& name, const std::string& type_name) {
    std::lock_guard<std::mutex> lock(mutex);
    auto it = topics.find(name);
    if (it != topics.end()) {
      if (it->second->get_type_name() != type_name)
        throw DdsError("topic '" + name + "' is already used in this process with type " +
                       it->second->get_type_name() + ", not " + type_name);
      return it->second;
    }
    if (!types.count(type_name)) {
      fdds::TypeSupport ts(makeTypeSupport(type_name));
      if (ts.register_type(participant) != eprosima::fastrtps::types::ReturnCode_t::RETCODE_OK)
        throw DdsError("cannot register type " + type_name);
      types.emplace(type_name, ts);
    }
    fdds::Topic* t = participant->create_topic(name, type_name, fdds::TOPIC_QOS_DEFAULT);
    if (!t) throw DdsError("cannot create topic '" + name + "' of type " + type_name);
    topics[name] = t;
    return t;
  }

  // The largest serialized size the type's generated code declares: for unbounded sequences
  // Fast DDS assumes 100 elements, so a SyncedBatch "may" take 2 MB though it takes 25 kB.
  uint32_t maxSize(const std::string& type_name) {
    std::lock_guard<std::mutex> lock(mutex);
    auto it = types.find(type_name);
    return it == types.end() ? 0 : it->second->m_typeSize;
  }

  // In-process delivery (participant_detail::LocalReader): this participant's readers by GUID,
  // and the writers that deliver to them directly (whose DDS samples those readers leave).
  std::mutex local_mutex;
  std::map<Guid, std::shared_ptr<participant_detail::LocalReader>> local_readers;
  std::set<std::pair<Guid, Guid>> direct_pairs;  // (writer, reader) delivered in-process
  std::shared_ptr<participant_detail::LocalReader> localReader(const Guid& g) {
    std::lock_guard<std::mutex> lock(local_mutex);
    auto it = local_readers.find(g);
    return it == local_readers.end() ? nullptr : it->second;
  }
  bool deliversDirectly(const Guid& writer, const Guid& reader) {
    std::lock_guard<std::mutex> lock(local_mutex);
    return direct_pairs.count({writer, reader}) > 0;
  }
  eprosima::fastrtps::rtps::GuidPrefix_t prefix;  // this participant's (set once, at creation)

  std::function<void(const std::string&)> dropped;  // guarded by discovery_mutex
  std::atomic<int> dropped_count{0};
  // The participants dropped so far (their GUID prefixes): a writer of one of them went away
  // without ending its stream. Guarded by discovery_mutex.
  std::set<eprosima::fastrtps::rtps::GuidPrefix_t> dropped_prefixes;
  bool wasDropped(const eprosima::fastrtps::rtps::GuidPrefix_t& p) {
    std::lock_guard<std::mutex> lock(discovery_mutex);
    return dropped_prefixes.count(p) > 0;
  }

  void on_participant_discovery(
      fdds::DomainParticipant*,
      eprosima::fastrtps::rtps::ParticipantDiscoveryInfo&& info) override {
    if (info.status != eprosima::fastrtps::rtps::ParticipantDiscoveryInfo::DROPPED_PARTICIPANT)
      return;
    {
      std::lock_guard<std::mutex> lock(discovery_mutex);
      dropped_prefixes.insert(info.info.m_guid.guidPrefix);
    }
    dropped_count.fetch_add(1);
    std::lock_guard<std::mutex> lock(discovery_mutex);
    if (dropped) dropped(info.info.m_participantName.to_string());
  }
  void on_publisher_discovery(fdds::DomainParticipant*,
                              eprosima::fastrtps::rtps::WriterDiscoveryInfo&& info) override {
    report(info.info.topicName().to_string(), info.info.typeName().to_string(), true,
           info.status != eprosima::fastrtps::rtps::WriterDiscoveryInfo::REMOVED_WRITER,
           unicastLocators(info.info.remote_locators()));
  }
  void on_subscriber_discovery(fdds::DomainParticipant*,
                               eprosima::fastrtps::rtps::ReaderDiscoveryInfo&& info) override {
    report(info.info.topicName().to_string(), info.info.typeName().to_string(), false,
           info.status != eprosima::fastrtps::rtps::ReaderDiscoveryInfo::REMOVED_READER,
           unicastLocators(info.info.remote_locators()));
  }
  static std::vector<std::string> unicastLocators(
      const eprosima::fastrtps::rtps::RemoteLocatorList& locators) {
    std::vector<std::string> out;
    for (const auto& l : locators.unicast) {
      std::ostringstream s;
      s << l;
      out.push_back(s.str());
    }
    return out;
  }
  void report(const std::string& topic, const std::string& type, bool writer, bool alive,
              std::vector<std::string> locators) {
    std::lock_guard<std::mutex> lock(discovery_mutex);
    if (discovery) discovery({topic, type, writer, alive, std::move(locators)});
  }
};

}  // namespace fusion::runtime
