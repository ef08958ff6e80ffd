// A participant's construction: the transports (shared memory on a port no dead participant
// left, UDP whitelisted to the given interfaces), discovery (initial peers, a discovery server),
// security, and the shared-memory leftovers of dead processes.
#include "participant_impl.hpp"

namespace fusion::runtime {

using namespace participant_detail;  // NOLINT: the participant's shared Fast DDS helpers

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
  impl_->prefix = impl_->participant->guid().guidPrefix;
  impl_->publisher = impl_->participant->create_publisher(fdds::PUBLISHER_QOS_DEFAULT);
  impl_->subscriber = impl_->participant->create_subscriber(fdds::SUBSCRIBER_QOS_DEFAULT);
  if (!impl_->publisher || !impl_->subscriber) {
    impl_->participant->delete_contained_entities();
    fdds::DomainParticipantFactory::get_instance()->delete_participant(impl_->participant);
    throw DdsError("cannot create the publisher/subscriber of participant '" + name + "'");
  }
}

}  // namespace fusion::runtime
