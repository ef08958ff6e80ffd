#pragma once
// One DDS participant per process, shared by its components, and the typed-erased writers and
// readers the components' publishers and subscriptions sit on. The only header of the runtime
// whose implementation touches Fast DDS; it exposes none of Fast DDS's types.
//
// Network safety: the default transport is shared memory plus UDPv4 restricted to 127.0.0.1,
// with 127.0.0.1 as the only initial peer and no multicast at all, so nothing leaves loopback
// unless a launch file names other interfaces, peers or a discovery server.

#include <array>
#include <chrono>
#include <cstdint>
#include <functional>
#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

#include "fusion/runtime/qos.hpp"

namespace fusion::runtime {

/// One participant's DDS-Security credentials (the builtin PKI-DH authentication,
/// Access-Permissions and AES-GCM-GMAC plugins of Fast DDS). All empty: an unsecured participant.
/// Files are PEM (certificates, unencrypted private key) and S/MIME-signed XML (.p7s); see
/// security.hpp for the layout `fusion security init` writes.
struct SecurityFiles {
  std::string identity_ca;     // CA certificate that signed every identity of the vehicle
  std::string certificate;     // this participant's identity certificate
  std::string private_key;     // its private key
  std::string permissions_ca;  // CA that signed the governance and the permissions
  std::string governance;      // which topics are access-controlled and how they are protected
  std::string permissions;     // what this identity may publish and subscribe
  bool enabled() const { return !certificate.empty(); }
};

/// True for a dotted-quad IPv4 address (what a transport's interfaces and peers must be).
bool isIPv4(const std::string& s);

struct TransportConfig {
  bool shared_memory = true;
  std::vector<std::string> interfaces = {"127.0.0.1"};     // UDPv4 interface whitelist
  std::vector<std::string> initial_peers = {"127.0.0.1"};  // unicast discovery peers
  std::string discovery_server;      // "ip:port": use that Fast DDS discovery server (CLIENT mode)
  int max_initial_peers_range = 32;  // participants reached per peer address
  SecurityFiles security;  // from the launch file's `security:` block; set, shared memory is off
};

/// Thrown when a DDS entity cannot be created; says which entity and why.
class DdsError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// Something that happened to a topic endpoint, reported to its component.
struct TopicEvent {
  enum class Kind {
    kMatched,
    kUnmatched,
    kDeadlineMissed,
    kLivelinessLost,
    kLivelinessRegained,
    kUndecodable,  // a sample whose payload did not decode: dropped
    kSampleLost    // samples the writer sent that never reached this reader (Fast DDS's count)
  };
  Kind kind;
  int32_t total = 0;  // running total of this kind (matched: current count)
};
const char* toString(TopicEvent::Kind k);

/// A DDS entity's GUID: its participant's 12-byte prefix, then its 4-byte entity id.
using Guid = std::array<uint8_t, 16>;

class TopicWriter {
 public:
  virtual ~TopicWriter() = default;
  /// The DDS writer's GUID (zeros once closed).
  virtual Guid guid() const { return {}; }
  /// Publishes a sample of the writer's type; false when DDS refused it.
  virtual bool write(const void* sample) = 0;
  /// Blocks until every matched reliable reader has acknowledged every sample written, or the
  /// timeout passed (false then). The flow control of lossless replay: a writer that waits every
  /// half history depth can never overwrite a sample a reader has not received.
  virtual bool waitForAcknowledgments(int64_t timeout_ns) = 0;
  virtual int matchedReaders() const = 0;
  virtual const std::string& topic() const = 0;
  /// The writer's history depth (keep-last): the samples it can hold unacknowledged.
  virtual int historyDepth() const = 0;
  /// Deletes the DDS writer: its readers see it unmatched, which tells them the stream ended
  /// (a synchronizer stops waiting for it). write() returns false afterwards. Call it from the
  /// thread that writes, after waitForAcknowledgments.
  virtual void close() = 0;
};

class TopicReader {
 public:
  virtual ~TopicReader() = default;
  virtual Guid guid() const { return {}; }
  virtual int matchedWriters() const = 0;
  /// 1 when the writer whose leaving took this reader to no writer left without its stream
  /// ending: its participant was dropped (its lease expired: the process was killed or stopped
  /// too long, or its host was cut off); 0 otherwise, and while a writer is matched.
  virtual int writersLost() const { return 0; }
  virtual const std::string& topic() const = 0;
  /// Takes what a paused reader left in its DDS history (ReaderFlow), then unpauses it; or
  /// pauses it again (calling ReaderFlow::paused) when admit() says no. Not on a DDS thread.
  virtual void resume() {}
};

/// How a reader's samples flow on (Participant::createReader). Both optional.
struct ReaderFlow {
  /// Asked on the Fast DDS thread before each sample is taken: false pauses the reader. The
  /// samples stay in its DDS history, and a reliable reader's history (keep-all, history_depth
  /// samples) refuses more, unacknowledged, so the writer keeps and resends them: nothing is
  /// lost, and a writer that waits for acknowledgments is held back.
  std::function<bool()> admit;
  /// Called on the DDS thread when the reader pauses: arrange for resume() to run elsewhere.
  std::function<void()> paused;
  /// Set: a reader that admit() refuses does not pause but takes the sample and drops it,
  /// calling this (on the DDS thread) for each one. For best-effort topics (a live sensor): its
  /// writer never waits, and a late sample is worth less than the next one.
  std::function<void()> dropped;
};

/// A sample handed to a reader callback: type-erased, owned, safe to keep.
using SampleHandle = std::shared_ptr<const void>;

struct DiscoveredEndpoint {
  std::string topic, type_name;
  bool is_writer = true;
  bool alive = true;  // false when the endpoint went away
  // Where it takes user data, as Fast DDS prints locators: "SHM:[_]:7413" (shared memory: a
  // participant on its host uses it), "UDPv4:[127.0.0.1]:7413" (every other one).
  std::vector<std::string> unicast_locators;
  bool sharedMemory() const {
    for (const auto& l : unicast_locators)
      if (l.rfind("SHM:", 0) == 0) return true;
    return false;
  }
};

class Participant {
 public:
  /// Creates the process's participant. Throws DdsError naming the problem (bad address,
  /// domain out of range, Fast DDS refusal).
  Participant(int domain_id, const TransportConfig& transport, const std::string& name);
  ~Participant();
  Participant(const Participant&) = delete;
  Participant& operator=(const Participant&) = delete;

  int domain() const;
  /// The DDS participant's GUID.
  Guid guid() const;

  std::unique_ptr<TopicWriter> createWriter(const std::string& topic, const std::string& type_name,
                                            const QosSettings& qos,
                                            std::function<void(const TopicEvent&)> on_event = {});
  /// on_sample runs on a Fast DDS thread (or in resume()); components hand it to their strand.
  /// A reliable reader keeps all unread samples up to the history depth (ReaderFlow).
  std::unique_ptr<TopicReader> createReader(const std::string& topic, const std::string& type_name,
                                            const QosSettings& qos,
                                            std::function<void(SampleHandle)> on_sample,
                                            std::function<void(const TopicEvent&)> on_event = {},
                                            ReaderFlow flow = {});

  /// Reports every remote (and local) writer and reader discovered from now on.
  void onDiscovery(std::function<void(const DiscoveredEndpoint&)> callback);
  /// Calls `callback(name)` on a Fast DDS thread when a remote participant is dropped: its lease
  /// expired without it saying goodbye (its process crashed or was killed, or its host is gone).
  void onParticipantDropped(std::function<void(const std::string& name)> callback);
  /// Remote participants dropped so far (lease expired: crashed, killed or cut off), whether or
  /// not a callback is set. A writer of such a one went away without its stream ending.
  int droppedParticipants() const;

  struct Impl;

 private:
  std::shared_ptr<Impl> impl_;
};

/// Removes the shared-memory port files that nobody listens on any more and that
/// `fastdds shm clean` cannot see: a port of this runtime's range (participant.cpp) with no lock
/// file and unchanged for `min_age`. A process killed while it wrote to a peer's port leaves that
/// port's use count raised, so the peer does not remove it when it closes (52 KB each). Processes
/// that still map such a file keep their mapping. Returns how many ports were removed.
int removeSharedMemoryLeftovers(std::chrono::seconds min_age = std::chrono::seconds(10));

/// Blocks until pred() is true or the timeout passes; returns pred().
bool waitFor(const std::function<bool()>& pred, std::chrono::milliseconds timeout);

}  // namespace fusion::runtime
