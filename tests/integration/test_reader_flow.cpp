// How a reader's samples flow on when its component cannot take them (ReaderFlow,
// participant.hpp), on a real DDS domain: a reliable reader pauses and loses nothing, in order; a
// best-effort one drops what it cannot take, each drop counted, and never holds its writer back.
// The writers are on a second participant (another process's, as Fast DDS sees it): a writer of
// the reader's own participant hands it its samples directly, without DDS (participant.hpp).
#include <gtest/gtest.h>

#include <atomic>
#include <chrono>
#include <functional>
#include <mutex>
#include <thread>
#include <vector>

#include "fusion/runtime/participant.hpp"
#include "fusion/runtime/wire_types.hpp"
#include "test_domain.hpp"

using namespace std::chrono_literals;
using namespace fusion::runtime;
namespace msg = fusion::msg;

namespace {

Participant& participant() {
  static Participant p(fusion::test::testDomain(), TransportConfig{}, "test-reader-flow");
  return p;
}
Participant& elsewhere() {  // the writers' participant
  static Participant p(fusion::test::testDomain(), TransportConfig{}, "test-reader-flow-writer");
  return p;
}

struct Received {
  std::mutex m;
  std::vector<int64_t> stamps;
  std::size_t size() {
    std::lock_guard<std::mutex> lock(m);
    return stamps.size();
  }
  void add(const SampleHandle& s) {
    std::lock_guard<std::mutex> lock(m);
    stamps.push_back(static_cast<const msg::Imu*>(s.get())->header().stamp_ns());
  }
};

msg::Imu imu(int64_t stamp) {
  msg::Imu m;
  m.header().stamp_ns(stamp);
  m.header().source("flow_test");
  return m;
}

bool waitUntil(const std::function<bool()>& done, std::chrono::milliseconds timeout = 10s) {
  return waitFor(done, timeout);
}

}  // namespace

TEST(ReaderFlow, AReliableReaderPausesWhenRefusedAndResumesWithEverySampleInOrder) {
  QosSettings qos;
  qos.reliable = true;
  qos.history_depth = 100;
  std::atomic<bool> open{false};
  std::atomic<int> pauses{0};
  Received got;
  auto reader = participant().createReader(
      "flow_reliable", WireTraits<msg::Imu>::name, qos, [&](SampleHandle s) { got.add(s); }, {},
      ReaderFlow{[&] { return open.load(); }, [&] { ++pauses; }, {}});
  auto writer = elsewhere().createWriter("flow_reliable", WireTraits<msg::Imu>::name, qos);
  ASSERT_TRUE(waitUntil([&] { return writer->matchedReaders() == 1; }));

  constexpr int kN = 60;  // below the depth: the paused reader's history holds them all
  for (int i = 0; i < kN; ++i) {
    const msg::Imu m = imu(1000 + i);
    ASSERT_TRUE(writer->write(&m));
  }
  ASSERT_TRUE(waitUntil([&] { return pauses.load() > 0; }));
  std::this_thread::sleep_for(200ms);
  EXPECT_EQ(got.size(), 0u) << "a refused reader handed samples on";

  open = true;
  reader->resume();  // where the node's executor would run it
  ASSERT_TRUE(waitUntil([&] { return got.size() >= static_cast<std::size_t>(kN); }));
  // Written after the resume: delivered directly again.
  const msg::Imu late = imu(5000);
  ASSERT_TRUE(writer->write(&late));
  ASSERT_TRUE(waitUntil([&] { return got.size() >= static_cast<std::size_t>(kN + 1); }));
  std::this_thread::sleep_for(100ms);
  std::lock_guard<std::mutex> lock(got.m);
  ASSERT_EQ(got.stamps.size(), static_cast<std::size_t>(kN + 1));
  for (int i = 0; i < kN; ++i)
    EXPECT_EQ(got.stamps[i], 1000 + i) << "sample " << i;
  EXPECT_EQ(got.stamps[kN], 5000);
  EXPECT_EQ(pauses.load(), 1);
}

TEST(ReaderFlow, ABestEffortReaderDropsAndCountsWhatItCannotTakeAndNeverPauses) {
  QosSettings qos;
  qos.reliable = false;
  qos.history_depth = 10;
  std::atomic<bool> open{false};
  std::atomic<int> pauses{0}, dropped{0};
  Received got;
  auto reader = participant().createReader(
      "flow_best_effort", WireTraits<msg::Imu>::name, qos, [&](SampleHandle s) { got.add(s); }, {},
      ReaderFlow{[&] { return open.load(); }, [&] { ++pauses; }, [&] { ++dropped; }});
  auto writer = elsewhere().createWriter("flow_best_effort", WireTraits<msg::Imu>::name, qos);
  ASSERT_TRUE(waitUntil([&] { return writer->matchedReaders() == 1; }));

  // Refused: every sample is taken and dropped, one count each (more than the history depth:
  // none waits in the history to be replaced silently).
  constexpr int kDropped = 50;
  for (int i = 0; i < kDropped; ++i) {
    const msg::Imu m = imu(1000 + i);
    ASSERT_TRUE(writer->write(&m));
  }
  ASSERT_TRUE(waitUntil([&] { return dropped.load() >= kDropped; }))
      << "dropped " << dropped.load() << " of " << kDropped;
  std::this_thread::sleep_for(100ms);
  EXPECT_EQ(dropped.load(), kDropped);
  EXPECT_EQ(got.size(), 0u);
  EXPECT_EQ(pauses.load(), 0) << "a best-effort reader paused";

  // Admitted again: the next samples flow, none of the dropped ones comes back.
  open = true;
  for (int i = 0; i < 5; ++i) {
    const msg::Imu m = imu(2000 + i);
    ASSERT_TRUE(writer->write(&m));
  }
  ASSERT_TRUE(waitUntil([&] { return got.size() >= 5u; }));
  std::this_thread::sleep_for(100ms);
  std::lock_guard<std::mutex> lock(got.m);
  EXPECT_EQ(got.stamps, (std::vector<int64_t>{2000, 2001, 2002, 2003, 2004}));
  EXPECT_EQ(dropped.load(), kDropped);
}

// A transient-local writer hands a new reader its history as soon as they match, which may be
// before create_datareader() has returned the reader: the samples must be taken all the same
// (taking from the reader not yet returned crashed a node at start-up, 2026-12-22).
TEST(ReaderFlow, SamplesThatComeWhileTheReaderIsCreatedAreTaken) {
  QosSettings qos;
  qos.reliable = true;
  qos.transient_local = true;
  qos.history_depth = 100;
  auto writer = participant().createWriter("flow_history", WireTraits<msg::Imu>::name, qos);
  for (int i = 0; i < 50; ++i) {
    msg::Imu m = imu(i);
    ASSERT_TRUE(writer->write(&m));
  }
  for (int round = 0; round < 20; ++round) {
    Received got;
    auto reader = participant().createReader("flow_history", WireTraits<msg::Imu>::name, qos,
                                             [&](SampleHandle s) { got.add(s); });
    ASSERT_TRUE(waitUntil([&] { return got.size() >= 50; }))
        << "round " << round << ": " << got.size() << " of 50";
    std::lock_guard<std::mutex> lock(got.m);
    for (int i = 0; i < 50; ++i)
      ASSERT_EQ(got.stamps[static_cast<std::size_t>(i)], i) << "round " << round;
  }
}
