// The one place that speaks Fast DDS (with wire_types.cpp for the type support).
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

const char* toString(TopicEvent::Kind k) {
  switch (k) {
    case TopicEvent::Kind::kMatched:
      return "matched";
    case TopicEvent::Kind::kUnmatched:
      return "unmatched";
    case TopicEvent::Kind::kDeadlineMissed:
      return "deadline missed";
    case TopicEvent::Kind::kLivelinessLost:
      return "liveliness lost";
    case TopicEvent::Kind::kLivelinessRegained:
      return "liveliness regained";
    case TopicEvent::Kind::kUndecodable:
      return "undecodable sample";
    case TopicEvent::Kind::kSampleLost:
      return "samples lost";
  }
  return "?";
}

QosSettings defaultQos(QosRole role) {
  QosSettings q;
  switch (role) {
    case QosRole::kSensor:
      q.history_depth = 100;
      break;
    case QosRole::kEstimate:
      q.history_depth = 10;
      break;
    case QosRole::kCommand:
      q.transient_local = true;
      q.history_depth = 10;
      break;
    case QosRole::kHealth:
      q.transient_local = true;
      q.history_depth = 1;
      break;
  }
  return q;
}

bool waitFor(const std::function<bool()>& pred, std::chrono::milliseconds timeout) {
  const auto end = std::chrono::steady_clock::now() + timeout;
  while (!pred()) {
    if (std::chrono::steady_clock::now() >= end) return pred();
    std::this_thread::sleep_for(std::chrono::milliseconds(2));
  }
  return true;
}

namespace {

// Types whose declared maximum serialized size is above this get payloads of the size each
// sample takes (reused), not preallocated at that maximum: a 2 MB payload per history slot cost
// the 1 kHz replay a quarter of its speed in allocations.
constexpr uint32_t kLargeType = 256 * 1024;

Guid toGuid(const eprosima::fastrtps::rtps::GUID_t& g) {
  Guid out{};
  std::memcpy(out.data(), g.guidPrefix.value, 12);
  std::memcpy(out.data() + 12, g.entityId.value, 4);
  return out;
}

Duration_t toDuration(int64_t ns) {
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

}  // namespace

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

namespace {

// What writer and reader listeners share: the matched count and the event callback.
class EndpointEvents {
 protected:
  explicit EndpointEvents(std::function<void(const TopicEvent&)> on_event)
      : on_event_(std::move(on_event)) {}
  void emit(TopicEvent::Kind k, int32_t total) {
    if (on_event_) on_event_({k, total});
  }
  void matchedChanged(int32_t current, int32_t change) {
    matched_ = current;
    emit(change > 0 ? TopicEvent::Kind::kMatched : TopicEvent::Kind::kUnmatched, current);
  }
  std::atomic<int> matched_{0};

 private:
  std::function<void(const TopicEvent&)> on_event_;
};

class WriterImpl final : public TopicWriter, public fdds::DataWriterListener, EndpointEvents {
 public:
  WriterImpl(std::shared_ptr<Participant::Impl> p, std::string topic, int depth,
             std::function<void(const TopicEvent&)> on_event)
      : EndpointEvents(std::move(on_event)),
        p_(std::move(p)),
        topic_(std::move(topic)),
        depth_(depth) {}
  ~WriterImpl() override { close(); }
  void close() override {
    std::lock_guard<std::mutex> lock(close_mutex_);
    if (!writer_) return;
    writer_->set_listener(nullptr);
    p_->publisher->delete_datawriter(writer_);
    writer_ = nullptr;
  }
  bool write(const void* sample) override {
    return writer_ && writer_->write(const_cast<void*>(sample));
  }
  Guid guid() const override {
    std::lock_guard<std::mutex> lock(close_mutex_);
    return writer_ ? toGuid(writer_->guid()) : Guid{};
  }
  // Also asked from another thread (Node::unacknowledged) than the one that writes and closes.
  // A zero-timeout query while the writer's own thread waits does not block: it is "not yet".
  bool waitForAcknowledgments(int64_t timeout_ns) override {
    std::unique_lock<std::mutex> lock(close_mutex_, std::defer_lock);
    if (timeout_ns > 0)
      lock.lock();
    else if (!lock.try_lock())
      return false;
    if (!writer_) return true;
    const eprosima::fastrtps::Duration_t d(static_cast<int32_t>(timeout_ns / 1000000000),
                                           static_cast<uint32_t>(timeout_ns % 1000000000));
    return writer_->wait_for_acknowledgments(d) ==
           eprosima::fastrtps::types::ReturnCode_t::RETCODE_OK;
  }
  int matchedReaders() const override { return matched_.load(); }
  const std::string& topic() const override { return topic_; }
  int historyDepth() const override { return depth_; }

  void on_publication_matched(fdds::DataWriter*, const fdds::PublicationMatchedStatus& s) override {
    matchedChanged(s.current_count, s.current_count_change);
  }
  void on_offered_deadline_missed(fdds::DataWriter*,
                                  const fdds::OfferedDeadlineMissedStatus& s) override {
    emit(TopicEvent::Kind::kDeadlineMissed, s.total_count);
  }
  void on_liveliness_lost(fdds::DataWriter*, const fdds::LivelinessLostStatus& s) override {
    emit(TopicEvent::Kind::kLivelinessLost, s.total_count);
  }
  fdds::DataWriter* writer_ = nullptr;

 private:
  mutable std::mutex close_mutex_;
  std::shared_ptr<Participant::Impl> p_;
  std::string topic_;
  int depth_;
};

class ReaderImpl final : public TopicReader, public fdds::DataReaderListener, EndpointEvents {
 public:
  ReaderImpl(std::shared_ptr<Participant::Impl> p, std::string topic, std::string type,
             std::function<void(SampleHandle)> on_sample,
             std::function<void(const TopicEvent&)> on_event, ReaderFlow flow)
      : EndpointEvents(std::move(on_event)),
        p_(std::move(p)),
        topic_(std::move(topic)),
        type_(std::move(type)),
        on_sample_(std::move(on_sample)),
        flow_(std::move(flow)) {}
  ~ReaderImpl() override {
    if (fdds::DataReader* r = reader_.load()) {
      r->set_listener(nullptr);
      p_->subscriber->delete_datareader(r);
    }
  }
  int matchedWriters() const override { return matched_.load(); }
  Guid guid() const override {
    const fdds::DataReader* r = reader_.load();
    return r ? toGuid(r->guid()) : Guid{};
  }
  const std::string& topic() const override { return topic_; }
  // The writers that left since the reader last had one whose participant was dropped: asked
  // when needed, so the order of Fast DDS's two callbacks (the unmatch, the participant's drop)
  // does not matter.
  int writersLost() const override {
    std::vector<eprosima::fastrtps::rtps::GuidPrefix_t> left;
    {
      std::lock_guard<std::mutex> lock(left_mutex_);
      if (matched_.load() > 0) return 0;
      left = left_;
    }
    int n = 0;
    for (const auto& p : left)
      n += p_->wasDropped(p) ? 1 : 0;
    return n;
  }

  void on_data_available(fdds::DataReader* r) override {
    // A sample can come while create_datareader() is still running, before it returned the
    // reader (a transient-local writer of another process answers the reader's announcement at
    // once): the reader is the one Fast DDS names here. Taking from the unset member crashed a
    // node at start-up (SIGSEGV in take_next_sample, 1 of 10 four-process runs, 2026-12-22).
    fdds::DataReader* none = nullptr;
    reader_.compare_exchange_strong(none, r);
    {
      std::lock_guard<std::mutex> lock(pause_mutex_);
      if (paused_) {  // resume() takes it; tell it to look again
        pending_ = true;
        return;
      }
    }
    if (takeAll()) return;
    // Paused: resume() (elsewhere) takes the rest. Never here: this is a DDS thread.
    if (flow_.paused) flow_.paused();
  }

  void resume() override {
    if (!reader_.load()) return;
    for (;;) {
      {
        std::lock_guard<std::mutex> lock(pause_mutex_);
        pending_ = false;
      }
      if (!takeAll()) {  // full again: stay paused, resume later
        if (flow_.paused) flow_.paused();
        return;
      }
      std::lock_guard<std::mutex> lock(pause_mutex_);
      if (!pending_) {
        paused_ = false;
        return;
      }
    }
  }

  void on_subscription_matched(fdds::DataReader*,
                               const fdds::SubscriptionMatchedStatus& s) override {
    {
      // The writer whose leaving took the reader to none: whether its participant was dropped
      // says whether the input was cut or ended (one that leaves while another writer is
      // matched, a crashed node's old participant after its respawn, ends nothing).
      std::lock_guard<std::mutex> lock(left_mutex_);
      if (s.current_count_change > 0) left_.clear();
      if (s.current_count_change < 0 && s.current_count == 0) {
        eprosima::fastrtps::rtps::GUID_t g;
        eprosima::fastrtps::rtps::iHandle2GUID(g, s.last_publication_handle);
        left_.push_back(g.guidPrefix);
      }
    }
    matchedChanged(s.current_count, s.current_count_change);
  }
  void on_requested_deadline_missed(fdds::DataReader*,
                                    const fdds::RequestedDeadlineMissedStatus& s) override {
    emit(TopicEvent::Kind::kDeadlineMissed, s.total_count);
  }
  void on_liveliness_changed(fdds::DataReader*, const fdds::LivelinessChangedStatus& s) override {
    if (s.not_alive_count_change > 0) emit(TopicEvent::Kind::kLivelinessLost, s.not_alive_count);
    if (s.alive_count_change > 0) emit(TopicEvent::Kind::kLivelinessRegained, s.alive_count);
  }
  void on_sample_lost(fdds::DataReader*, const fdds::SampleLostStatus& s) override {
    if (s.total_count_change > 0) emit(TopicEvent::Kind::kSampleLost, s.total_count);
  }
  std::atomic<fdds::DataReader*> reader_{nullptr};

 private:
  // Takes and hands on every available sample; false when admit() paused the reader first.
  bool takeAll() {
    fdds::SampleInfo info;
    for (;;) {
      const bool drop = flow_.admit && !flow_.admit();
      if (drop && !flow_.dropped) {
        std::lock_guard<std::mutex> lock(pause_mutex_);
        paused_ = true;
        return false;
      }
      std::shared_ptr<void> data = makeSample(type_);
      (void)takeUndecodable();
      const auto rc = reader_.load()->take_next_sample(data.get(), &info);
      // A payload that did not decode: Fast DDS 2.9.1 removes it and answers NO_DATA, whatever
      // may follow it in the history, so look again.
      if (takeUndecodable()) {
        emit(TopicEvent::Kind::kUndecodable, ++undecodable_);
        continue;
      }
      if (rc != eprosima::fastrtps::types::ReturnCode_t::RETCODE_OK) return true;
      if (!info.valid_data) continue;
      if (drop)
        flow_.dropped();
      else if (on_sample_)
        on_sample_(std::move(data));
    }
  }

  std::shared_ptr<Participant::Impl> p_;
  std::string topic_, type_;
  std::function<void(SampleHandle)> on_sample_;
  ReaderFlow flow_;
  std::mutex pause_mutex_;
  bool paused_ = false;   // admit() said no: only resume() takes
  bool pending_ = false;  // data arrived while paused
  int32_t undecodable_ = 0;
  mutable std::mutex left_mutex_;
  // The participant of the writer whose leaving took the reader to none (since the last match).
  std::vector<eprosima::fastrtps::rtps::GuidPrefix_t> left_;
};

}  // namespace

namespace {

// The shared-memory port of a participant's user data: one that no segment in /dev/shm has, so a
// participant never takes over the port of one that died. Fast DDS 2.9 derives the port from the
// participant id, and a node restarted after SIGKILL gets the dead one's id, hence its port. The
// live peers keep writing into the dead one's segment (still mapped by them) while the new one
// listens on a new segment of the same name; Fast DDS notices only if the dead listener was
// waiting when it died (eProsima/Fast-DDS#2811), so the stream to a respawned node sometimes never
// resumed (LaunchProcesses.RespawnedNodeResumes, 1 CI run in ~25). Peers learn the port from
// discovery, so any free number does. The range lies above every port Fast DDS derives itself
// (at most 7400 + 250 * 232 + 11 + 2 * 119 = 65649) and within five digits, the only port names
// that `fastdds shm clean` recognises (its pattern is fastrtps_port\d{,5}_el).
constexpr uint32_t kFirstShmPort = 70000, kLastShmPort = 99999;

uint32_t freshSharedMemoryPort() {
  static std::mutex m;
  static std::mt19937 rng(std::random_device{}() ^ static_cast<unsigned>(getpid()));
  std::lock_guard<std::mutex> lock(m);
  std::uniform_int_distribution<uint32_t> pick(kFirstShmPort, kLastShmPort);
  for (int attempt = 0; attempt < 100; ++attempt) {
    const uint32_t port = pick(rng);
    const std::string segment = "/dev/shm/fastrtps_port" + std::to_string(port);
    const std::string mutex = "/dev/shm/sem.fastrtps_port" + std::to_string(port) + "_mutex";
    if (access(segment.c_str(), F_OK) != 0 && access(mutex.c_str(), F_OK) != 0) return port;
  }
  throw DdsError("no free shared-memory port found in /dev/shm after 100 tries");
}

// The shared-memory locator of this host for `port`, as the transport itself forms it (the
// address carries the host's id, by which a peer tells that the locator is reachable).
Locator_t sharedMemoryLocator(const frtps::SharedMemTransportDescriptor& descriptor,
                              uint32_t port) {
  std::unique_ptr<frtps::TransportInterface> shm(descriptor.create_transport());
  eprosima::fastdds::rtps::LocatorList list;
  if (!shm || !shm->getDefaultUnicastLocators(list, port) || list.empty())
    throw DdsError("the shared-memory transport gave no unicast locator");
  return *list.begin();
}

}  // namespace

int removeSharedMemoryLeftovers(std::chrono::seconds min_age) {
  int removed = 0;
  DIR* dir = opendir("/dev/shm");
  if (!dir) return 0;
  const std::string prefix = "fastrtps_port";
  const time_t now = time(nullptr);
  while (const dirent* e = readdir(dir)) {
    const std::string name = e->d_name;
    if (name.rfind(prefix, 0) != 0 || name.size() == prefix.size()) continue;
    const std::string digits = name.substr(prefix.size());
    if (digits.size() > 5 || digits.find_first_not_of("0123456789") != std::string::npos) continue;
    const auto port = static_cast<uint32_t>(std::stoul(digits));
    if (port < kFirstShmPort || port > kLastShmPort) continue;
    const std::string path = "/dev/shm/" + name;
    struct stat st {};
    if (access((path + "_el").c_str(), F_OK) == 0 || stat(path.c_str(), &st) != 0) continue;
    if (now - st.st_mtime < min_age.count()) continue;  // may be a port being created now
    if (unlink(path.c_str()) == 0) ++removed;
    unlink(("/dev/shm/sem." + name + "_mutex").c_str());
  }
  closedir(dir);
  return removed;
}

bool isIPv4(const std::string& s) {
  in_addr a{};
  return inet_pton(AF_INET, s.c_str(), &a) == 1;
}

Participant::Participant(int domain_id, const TransportConfig& transport, const std::string& name)
    : impl_(std::make_shared<Impl>()) {
  // Links the per-thread cache of Fast DDS's gettid calls into every program (see its file).
  static_cast<void>(detail::threadIdCached());
  if (domain_id < 0 || domain_id > kMaxDomainId)
    throw DdsError("domain id must be in 0.." + std::to_string(kMaxDomainId) +
                   " (ports are 7400 + 250 * domain + ...), got " + std::to_string(domain_id));
  for (const auto& a : transport.interfaces)
    if (!isIPv4(a)) throw DdsError("transport interface '" + a + "' is not an IPv4 address");
  for (const auto& a : transport.initial_peers)
    if (!isIPv4(a)) throw DdsError("initial peer '" + a + "' is not an IPv4 address");
  if (transport.interfaces.empty())
    throw DdsError("transport needs at least one UDP interface (e.g. 127.0.0.1)");

  fdds::DomainParticipantQos qos = fdds::PARTICIPANT_QOS_DEFAULT;
  qos.name(name);
  qos.transport().use_builtin_transports = false;
  // No shared memory with DDS-Security: on Fast DDS 2.9.1 the secured shared-memory path stalls
  // streams for good and aborts in add_statistics_submessage (docs/runtime.md, "Security").
  const bool shm = transport.shared_memory && !transport.security.enabled();
  auto shm_descriptor = std::make_shared<frtps::SharedMemTransportDescriptor>();
  if (shm) qos.transport().user_transports.push_back(shm_descriptor);
  auto udp = std::make_shared<frtps::UDPv4TransportDescriptor>();
  udp->interfaceWhiteList = transport.interfaces;
  udp->maxInitialPeersRange = static_cast<uint32_t>(transport.max_initial_peers_range);
  qos.transport().user_transports.push_back(udp);
  // Send buffers may grow. Within one process Fast DDS delivers inside write(): a writing thread
  // holds a send buffer while the reader's callback runs on it, and a component that publishes
  // from that callback needs a second one. With the fixed pool (the default, sized from the
  // number of threads) the driver threads of a vehicle each held one and waited for another:
  // every thread in SendBuffersManager::get_buffer, nothing streamed (demo.yaml with nav_now,
  // 2026-12-16). A few extra buffers cost nothing; a deadlock costs the run.
  qos.allocation().send_buffers.dynamic = true;

  auto& builtin = qos.wire_protocol().builtin;
  // No multicast anywhere: discovery goes to the named unicast peers (or the server).
  builtin.metatrafficMulticastLocatorList.clear();
  builtin.initialPeersList.clear();
  for (const auto& peer : transport.initial_peers) {
    Locator_t loc;
    IPLocator::setIPv4(loc, peer);
    builtin.initialPeersList.push_back(loc);
  }
  for (const auto& iface : transport.interfaces) {
    Locator_t loc;
    IPLocator::setIPv4(loc, iface);
    loc.port = 0;  // Fast DDS picks the well-known unicast metatraffic port
    builtin.metatrafficUnicastLocatorList.push_back(loc);
    // User data: UDP on the whitelisted interfaces (port 0: Fast DDS picks the well-known one).
    Locator_t user;
    IPLocator::setIPv4(user, iface);
    qos.wire_protocol().default_unicast_locator_list.push_back(user);
  }
  // And, with shared memory on, a shared-memory locator. The list given here is the only one
  // announced: without this entry every sample between two processes of one host went over UDP
  // loopback (2026-12-22: a fifth of the sensors' process CPU in sendto). A peer on the same host
  // is reached by shared memory, one elsewhere by UDP. The port is a fresh one (see above).
  if (shm)
    qos.wire_protocol().default_unicast_locator_list.push_back(
        sharedMemoryLocator(*shm_descriptor, freshSharedMemoryPort()));
  if (!transport.discovery_server.empty()) {
    const auto colon = transport.discovery_server.rfind(':');
    const std::string ip = transport.discovery_server.substr(0, colon);
    int port = 0;
    try {
      port =
          colon == std::string::npos ? 0 : std::stoi(transport.discovery_server.substr(colon + 1));
    } catch (const std::exception&) {
    }
    if (!isIPv4(ip) || port <= 0 || port > 65535)
      throw DdsError("discovery_server must be ip:port, got '" + transport.discovery_server + "'");
    builtin.discovery_config.discoveryProtocol =
        eprosima::fastrtps::rtps::DiscoveryProtocol_t::CLIENT;
    frtps::RemoteServerAttributes server;
    server.ReadguidPrefix(frtps::DEFAULT_ROS2_SERVER_GUIDPREFIX);
    Locator_t loc;
    IPLocator::setIPv4(loc, ip);
    loc.port = static_cast<uint32_t>(port);
    server.metatrafficUnicastLocatorList.push_back(loc);
    builtin.discovery_config.m_DiscoveryServers.push_back(server);
    builtin.initialPeersList.clear();
  }

  if (transport.security.enabled()) {
    // Fast DDS reports bad credentials as a bare "initialization error": name the file first.
    if (const std::string why = checkIdentity(transport.security); !why.empty())
      throw DdsError("DDS-Security credentials of participant '" + name + "' refused: " + why);
    const SecurityFiles& f = transport.security;
    auto& props = qos.properties().properties();
    const std::string pki = "dds.sec.auth.builtin.PKI-DH.";
    const std::string ac = "dds.sec.access.builtin.Access-Permissions.";
    props.emplace_back("dds.sec.auth.plugin", "builtin.PKI-DH");
    props.emplace_back(pki + "identity_ca", "file://" + f.identity_ca);
    props.emplace_back(pki + "identity_certificate", "file://" + f.certificate);
    props.emplace_back(pki + "private_key", "file://" + f.private_key);
    props.emplace_back("dds.sec.access.plugin", "builtin.Access-Permissions");
    props.emplace_back(ac + "permissions_ca", "file://" + f.permissions_ca);
    props.emplace_back(ac + "governance", "file://" + f.governance);
    props.emplace_back(ac + "permissions", "file://" + f.permissions);
    props.emplace_back("dds.sec.crypto.plugin", "builtin.AES-GCM-GMAC");
  }

  fdds::StatusMask mask = fdds::StatusMask::none();  // discovery callbacks only
  impl_->participant = fdds::DomainParticipantFactory::get_instance()->create_participant(
      static_cast<fdds::DomainId_t>(domain_id), qos, impl_.get(), mask);
  if (!impl_->participant)
    throw DdsError("Fast DDS refused to create the participant '" + name + "' on domain " +
                   std::to_string(domain_id) +
                   (transport.security.enabled()
                        ? " (check the transport addresses and the security files: " +
                              transport.security.certificate + ", " +
                              transport.security.permissions + ")"
                        : " (check the transport addresses)"));
  impl_->publisher = impl_->participant->create_publisher(fdds::PUBLISHER_QOS_DEFAULT);
  impl_->subscriber = impl_->participant->create_subscriber(fdds::SUBSCRIBER_QOS_DEFAULT);
  if (!impl_->publisher || !impl_->subscriber) {
    impl_->participant->delete_contained_entities();
    fdds::DomainParticipantFactory::get_instance()->delete_participant(impl_->participant);
    throw DdsError("cannot create the publisher/subscriber of participant '" + name + "'");
  }
}

Participant::~Participant() {
  {
    std::lock_guard<std::mutex> lock(impl_->discovery_mutex);
    impl_->discovery = nullptr;
    impl_->dropped = nullptr;
  }
  impl_->participant->set_listener(nullptr);
  impl_->participant->delete_contained_entities();
  fdds::DomainParticipantFactory::get_instance()->delete_participant(impl_->participant);
}

Guid Participant::guid() const {
  return toGuid(impl_->participant->guid());
}

int Participant::domain() const {
  return static_cast<int>(impl_->participant->get_domain_id());
}

std::unique_ptr<TopicWriter> Participant::createWriter(
    const std::string& topic, const std::string& type_name, const QosSettings& qos,
    std::function<void(const TopicEvent&)> on_event) {
  fdds::Topic* t = impl_->topic(topic, type_name);
  auto w = std::make_unique<WriterImpl>(impl_, topic, qos.history_depth, std::move(on_event));
  fdds::DataWriterQos wq = fdds::DATAWRITER_QOS_DEFAULT;
  applyCommon(wq, qos);
  wq.publish_mode().kind = fdds::SYNCHRONOUS_PUBLISH_MODE;
  if (impl_->maxSize(type_name) > kLargeType)
    wq.endpoint().history_memory_policy = eprosima::fastrtps::rtps::DYNAMIC_REUSABLE_MEMORY_MODE;
  // Heartbeats (the writer asking readers to acknowledge) every 5 ms instead of Fast DDS's 3 s:
  // they are sent only while samples are unacknowledged, and lossless flow control
  // (waitForAcknowledgments) would otherwise stall up to 3 s per wait across processes.
  wq.reliable_writer_qos().times.heartbeatPeriod = eprosima::fastrtps::Duration_t(0, 5'000'000);
  w->writer_ = impl_->publisher->create_datawriter(t, wq, w.get(), fdds::StatusMask::all());
  if (!w->writer_) throw DdsError("cannot create a writer on topic '" + topic + "'");
  return w;
}

std::unique_ptr<TopicReader> Participant::createReader(
    const std::string& topic, const std::string& type_name, const QosSettings& qos,
    std::function<void(SampleHandle)> on_sample, std::function<void(const TopicEvent&)> on_event,
    ReaderFlow flow) {
  fdds::Topic* t = impl_->topic(topic, type_name);
  auto r = std::make_unique<ReaderImpl>(impl_, topic, type_name, std::move(on_sample),
                                        std::move(on_event), std::move(flow));
  fdds::DataReaderQos rq = fdds::DATAREADER_QOS_DEFAULT;
  applyCommon(rq, qos);
  if (qos.reliable) {
    // Keep all unread samples up to the depth, and refuse more (unacknowledged: the writer keeps
    // them and resends): a paused reader (ReaderFlow) never has its oldest unread sample
    // replaced, as keep-last would.
    rq.history().kind = fdds::KEEP_ALL_HISTORY_QOS;
    rq.resource_limits().max_samples = qos.history_depth;
    rq.resource_limits().max_samples_per_instance = qos.history_depth;
    rq.resource_limits().allocated_samples = std::min(qos.history_depth, 100);
  }
  if (impl_->maxSize(type_name) > kLargeType)
    rq.endpoint().history_memory_policy = eprosima::fastrtps::rtps::DYNAMIC_REUSABLE_MEMORY_MODE;
  r->reader_ = impl_->subscriber->create_datareader(t, rq, r.get(), fdds::StatusMask::all());
  if (!r->reader_.load()) throw DdsError("cannot create a reader on topic '" + topic + "'");
  return r;
}

int Participant::droppedParticipants() const {
  return impl_->dropped_count.load();
}

void Participant::onParticipantDropped(std::function<void(const std::string&)> callback) {
  {
    std::lock_guard<std::mutex> lock(impl_->discovery_mutex);
    impl_->dropped = std::move(callback);
  }
  impl_->participant->set_listener(impl_.get(), fdds::StatusMask::none());
}

void Participant::onDiscovery(std::function<void(const DiscoveredEndpoint&)> callback) {
  {
    std::lock_guard<std::mutex> lock(impl_->discovery_mutex);
    impl_->discovery = std::move(callback);
  }
  impl_->participant->set_listener(impl_.get(), fdds::StatusMask::none());
}

}  // namespace fusion::runtime
