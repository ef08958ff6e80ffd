// Where a participant takes user data (participant.cpp), seen as its peers see it: the locators
// its readers and writers announce in discovery. With shared memory on, a shared-memory locator
// besides UDP on the whitelisted interfaces only; with it off, UDP only. Until 2026-12-22 the
// UDP list was given explicitly, so no shared-memory locator was announced and every sample
// between two processes of one host went through UDP loopback.
#include <gtest/gtest.h>

#include <chrono>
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
