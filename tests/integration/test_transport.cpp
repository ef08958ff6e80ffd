// Where a participant takes user data (participant.cpp), seen as its peers see it: the locators
// its readers and writers announce in discovery. With shared memory on, a shared-memory locator
// besides UDP on the whitelisted interfaces only; with it off, UDP only. Until 2026-12-22 the
// UDP list was given explicitly, so no shared-memory locator was announced and every sample
// between two processes of one host went through UDP loopback.
#include <fcntl.h>
#include <gtest/gtest.h>
#include <sys/stat.h>
#include <unistd.h>

#include <chrono>
#include <ctime>
#include <fstream>
#include <map>
#include <mutex>
#include <string>
#include <vector>

#include "fusion/runtime/participant.hpp"
#include "fusion/runtime/wire_types.hpp"
#include "test_domain.hpp"

using namespace std::chrono_literals;
using namespace fusion::runtime;

namespace {

// The locators of every endpoint on `topic` that `observer` discovers, by writer/reader.
struct Seen {
  std::mutex m;
  std::map<bool, std::vector<std::string>> locators;  // is_writer -> unicast locators
  bool has(bool writer) {
    std::lock_guard<std::mutex> lock(m);
    return locators.count(writer) > 0;
  }
  std::vector<std::string> of(bool writer) {
    std::lock_guard<std::mutex> lock(m);
    return locators[writer];
  }
};

void watch(Participant& observer, const std::string& topic, Seen& seen) {
  observer.onDiscovery([&seen, topic](const DiscoveredEndpoint& e) {
    if (e.topic != topic || !e.alive) return;
    std::lock_guard<std::mutex> lock(seen.m);
    seen.locators[e.is_writer] = e.unicast_locators;
  });
}

// Every locator is shared memory or UDP on 127.0.0.1: nothing else is ever announced.
void expectLoopbackOrSharedMemory(const std::vector<std::string>& locators) {
  for (const auto& l : locators)
    EXPECT_TRUE(l.rfind("SHM:", 0) == 0 || l.rfind("UDPv4:[127.0.0.1]:", 0) == 0) << l;
}

int count(const std::vector<std::string>& locators, const std::string& prefix) {
  int n = 0;
  for (const auto& l : locators)
    n += l.rfind(prefix, 0) == 0 ? 1 : 0;
  return n;
}

}  // namespace

TEST(Transport, SharedMemoryOnAnnouncesASharedMemoryLocatorBesideLoopbackUdp) {
  TransportConfig on;  // the default: shared memory + UDP on 127.0.0.1
  TransportConfig off;
  off.shared_memory = false;
  // A peer keeps only the locators its own transports can use: the observer has shared memory.
  Participant observer(fusion::test::testDomain(), on, "test-transport-observer");
  Participant a(fusion::test::testDomain(), on, "test-transport-shm");
  Participant b(fusion::test::testDomain(), off, "test-transport-udp");
  Seen seen;
  watch(observer, "transport_probe", seen);

  QosSettings qos;
  qos.reliable = true;
  auto writer = a.createWriter("transport_probe", WireTraits<fusion::msg::Imu>::name, qos);
  auto reader = b.createReader("transport_probe", WireTraits<fusion::msg::Imu>::name, qos,
                               [](SampleHandle) {});
  ASSERT_TRUE(waitFor([&] { return seen.has(true) && seen.has(false); }, 10s))
      << "the observer did not discover both endpoints";

  const auto a_writer = seen.of(true);   // a: shared memory on
  const auto b_reader = seen.of(false);  // b: shared memory off
  EXPECT_EQ(count(a_writer, "SHM:"), 1) << "shared memory on, yet no shared-memory locator";
  EXPECT_GE(count(a_writer, "UDPv4:[127.0.0.1]:"), 1) << "no UDP locator for peers elsewhere";
  // A fresh port of the runtime's range, not the one Fast DDS derives from the participant id
  // (which a participant restarted after a crash would share with the dead one).
  for (const auto& l : a_writer)
    if (l.rfind("SHM:", 0) == 0) {
      const long port = std::stol(l.substr(l.rfind(':') + 1));
      EXPECT_TRUE(port >= 70000 && port <= 99999) << l;
    }
  EXPECT_EQ(count(b_reader, "SHM:"), 0) << "shared memory off, yet a shared-memory locator";
  EXPECT_GE(count(b_reader, "UDPv4:[127.0.0.1]:"), 1);
  expectLoopbackOrSharedMemory(a_writer);
  expectLoopbackOrSharedMemory(b_reader);
  DiscoveredEndpoint e;
  e.unicast_locators = a_writer;
  EXPECT_TRUE(e.sharedMemory());
  e.unicast_locators = b_reader;
  EXPECT_FALSE(e.sharedMemory());
}

namespace {

std::string shmPath(uint32_t port, const std::string& suffix = "") {
  return "/dev/shm/fastrtps_port" + std::to_string(port) + suffix;
}

bool exists(const std::string& path) {
  return access(path.c_str(), F_OK) == 0;
}

void touch(const std::string& path, time_t age_s) {
  std::ofstream(path) << "x";
  const timespec t[2] = {{time(nullptr) - age_s, 0}, {time(nullptr) - age_s, 0}};
  utimensat(AT_FDCWD, path.c_str(), t, 0);
}

// A port number of the runtime's range (70000-99999) that no file in /dev/shm has.
uint32_t unusedPort(uint32_t from) {
  for (uint32_t p = from; p < 99999; ++p)
    if (!exists(shmPath(p)) && !exists(shmPath(p, "_el"))) return p;
  return 0;
}

}  // namespace

// The port files a killed process leaves behind, which `fastdds shm clean` cannot see (no lock
// file), are removed; a port with its lock file (someone listens) or one just made is not.
TEST(Transport, LeftoverSharedMemoryPortsAreRemovedAndLivePortsKept) {
  const uint32_t leftover = unusedPort(99000);
  const uint32_t listened = unusedPort(leftover + 1);
  const uint32_t fresh = unusedPort(listened + 1);
  ASSERT_NE(fresh, 0u);
  const std::string leftover_mutex =
      "/dev/shm/sem.fastrtps_port" + std::to_string(leftover) + "_mutex";
  touch(shmPath(leftover), 3600);
  touch(leftover_mutex, 3600);
  touch(shmPath(listened), 3600);
  touch(shmPath(listened, "_el"), 3600);
  touch(shmPath(fresh), 0);
  EXPECT_GE(removeSharedMemoryLeftovers(std::chrono::seconds(10)), 1);
  EXPECT_FALSE(exists(shmPath(leftover)));
  EXPECT_FALSE(exists(leftover_mutex));
  EXPECT_TRUE(exists(shmPath(listened)));
  EXPECT_TRUE(exists(shmPath(fresh)));
  for (const auto& p : {shmPath(listened), shmPath(listened, "_el"), shmPath(fresh)})
    unlink(p.c_str());
}
