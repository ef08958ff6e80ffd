// In-process delivery (participant.hpp): a writer hands the readers of its own participant a
// copy of each sample, without DDS, and writes to DDS for the readers elsewhere; a reader that
// gets both leaves the DDS copy. On a real DDS domain, with a second participant for "another
// process": every reader gets every sample exactly once, in order, whichever way it came; a
// transient-local writer's late readers (here or elsewhere) get its history.
#include <gtest/gtest.h>

#include <atomic>
#include <chrono>
#include <functional>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

#include "fusion/runtime/participant.hpp"
#include "fusion/runtime/wire_types.hpp"
#include "test_domain.hpp"

using namespace std::chrono_literals;
using namespace fusion::runtime;
namespace msg = fusion::msg;

namespace {

Participant& here() {
  static Participant p(fusion::test::testDomain(), TransportConfig{}, "test-in-process");
  return p;
}
Participant& elsewhere() {
  static Participant p(fusion::test::testDomain(), TransportConfig{}, "test-in-process-other");
  return p;
}

struct Received {
  std::mutex m;
  std::vector<int64_t> stamps;
  std::vector<std::thread::id> threads;
  std::size_t size() {
    std::lock_guard<std::mutex> lock(m);
    return stamps.size();
  }
  void add(const SampleHandle& s) {
    std::lock_guard<std::mutex> lock(m);
    stamps.push_back(static_cast<const msg::Imu*>(s.get())->header().stamp_ns());
    threads.push_back(std::this_thread::get_id());
  }
  std::function<void(SampleHandle)> callback() {
    return [this](SampleHandle s) { add(s); };
  }
};

msg::Imu imu(int64_t stamp) {
  msg::Imu m;
  m.header().stamp_ns(stamp);
  m.header().source("in_process_test");
  m.angular_rate_radps().x(0.001 * static_cast<double>(stamp));
  return m;
}

std::vector<int64_t> range(int64_t from, int64_t n) {
  std::vector<int64_t> v;
  for (int64_t i = 0; i < n; ++i)
    v.push_back(from + i);
  return v;
}

// Every expected sample arrived, and then (after a pause for stragglers) nothing more.
void expectExactly(Received& got, const std::vector<int64_t>& want, const std::string& who) {
  ASSERT_TRUE(waitFor([&] { return got.size() >= want.size(); }, 10s))
      << who << ": " << got.size() << " of " << want.size();
  std::this_thread::sleep_for(200ms);
  std::lock_guard<std::mutex> lock(got.m);
  EXPECT_EQ(got.stamps, want) << who;
}

QosSettings reliable(bool transient_local, int depth = 1000) {
  QosSettings q;
  q.reliable = true;
  q.transient_local = transient_local;
  q.history_depth = depth;
  return q;
}

}  // namespace

// A reader of the writer's own participant and one of another: each gets every sample once, in
// order; the one here is handed it inside write() (on the writing thread, before write returns),
// the other through DDS.
TEST(InProcess, AReaderHereAndOneElsewhereEachGetEverySampleOnceInOrder) {
  const QosSettings qos = reliable(false);
  Received near, far;
  auto r_near =
      here().createReader("inproc_mixed", WireTraits<msg::Imu>::name, qos, near.callback());
  auto r_far =
      elsewhere().createReader("inproc_mixed", WireTraits<msg::Imu>::name, qos, far.callback());
  auto w = here().createWriter("inproc_mixed", WireTraits<msg::Imu>::name, qos);
  ASSERT_TRUE(waitFor([&] { return w->matchedReaders() == 2; }, 10s));
  constexpr int kN = 300;
  for (int i = 0; i < kN; ++i) {
    const msg::Imu m = imu(100 + i);
    ASSERT_TRUE(w->write(&m));
    ASSERT_EQ(near.size(), static_cast<std::size_t>(i + 1)) << "not handed over inside write()";
  }
  expectExactly(near, range(100, kN), "the reader here");
  expectExactly(far, range(100, kN), "the reader elsewhere");
  std::lock_guard<std::mutex> lock(near.m);
  for (const auto& t : near.threads)
    ASSERT_EQ(t, std::this_thread::get_id());
}

// The copy a reader is handed is the sample as written, field for field, and the writer's own
// object may change at once after write() returns.
TEST(InProcess, AReaderIsHandedACopyNotTheWritersObject) {
  const QosSettings qos = reliable(false);
  std::vector<msg::Imu> got;
  std::mutex m;
  auto r = here().createReader("inproc_copy", WireTraits<msg::Imu>::name, qos, [&](SampleHandle s) {
    std::lock_guard<std::mutex> lock(m);
    got.push_back(*static_cast<const msg::Imu*>(s.get()));
  });
  auto w = here().createWriter("inproc_copy", WireTraits<msg::Imu>::name, qos);
  ASSERT_TRUE(waitFor([&] { return w->matchedReaders() == 1; }, 10s));
  msg::Imu sample = imu(7);
  sample.header().frame_id("imu_link");
  sample.temperature_c(21.5);
  ASSERT_TRUE(w->write(&sample));
  const msg::Imu written = sample;
  sample.header().stamp_ns(8);  // the writer reuses its object
  sample.temperature_c(-1);
  std::lock_guard<std::mutex> lock(m);
  ASSERT_EQ(got.size(), 1u);
  EXPECT_TRUE(got[0] == written);
}

// A transient-local writer: a reader here from the start is handed every sample; one created
// here after 50 samples, and one elsewhere created then, get the history first and then the
// rest, each exactly once and in order (the history comes through DDS).
TEST(InProcess, LateReadersOfATransientLocalWriterGetItsHistoryThenTheRestOnce) {
  const QosSettings qos = reliable(true, 1000);
  Received early, late_here, late_far;
  auto r_early =
      here().createReader("inproc_history", WireTraits<msg::Imu>::name, qos, early.callback());
  auto w = here().createWriter("inproc_history", WireTraits<msg::Imu>::name, qos);
  ASSERT_TRUE(waitFor([&] { return w->matchedReaders() == 1; }, 10s));
  for (int i = 0; i < 50; ++i) {
    const msg::Imu m = imu(i);
    ASSERT_TRUE(w->write(&m));
  }
  auto r_late =
      here().createReader("inproc_history", WireTraits<msg::Imu>::name, qos, late_here.callback());
  auto r_far = elsewhere().createReader("inproc_history", WireTraits<msg::Imu>::name, qos,
                                        late_far.callback());
  ASSERT_TRUE(waitFor([&] { return w->matchedReaders() == 3; }, 10s));
  ASSERT_TRUE(waitFor([&] { return late_here.size() >= 50 && late_far.size() >= 50; }, 10s))
      << late_here.size() << " and " << late_far.size() << " of the 50 in the history";
  for (int i = 50; i < 120; ++i) {
    const msg::Imu m = imu(i);
    ASSERT_TRUE(w->write(&m));
  }
  expectExactly(early, range(0, 120), "the reader from the start");
  expectExactly(late_here, range(0, 120), "the late reader here");
  expectExactly(late_far, range(0, 120), "the late reader elsewhere");
}

// A reader that goes away while its writer goes on is not handed anything after it is gone,
// and the writer's other readers are unaffected.
TEST(InProcess, AReaderDeletedMidStreamIsHandedNothingMore) {
  const QosSettings qos = reliable(false);
  std::atomic<int> gone_calls{0};
  Received stays;
  auto r_stays =
      here().createReader("inproc_delete", WireTraits<msg::Imu>::name, qos, stays.callback());
  auto r_goes = here().createReader("inproc_delete", WireTraits<msg::Imu>::name, qos,
                                    [&](SampleHandle) { ++gone_calls; });
  auto w = here().createWriter("inproc_delete", WireTraits<msg::Imu>::name, qos);
  ASSERT_TRUE(waitFor([&] { return w->matchedReaders() == 2; }, 10s));
  for (int i = 0; i < 10; ++i) {
    const msg::Imu m = imu(i);
    ASSERT_TRUE(w->write(&m));
  }
  r_goes.reset();
  const int before = gone_calls.load();
  EXPECT_EQ(before, 10);
  for (int i = 10; i < 20; ++i) {
    const msg::Imu m = imu(i);
    ASSERT_TRUE(w->write(&m));
  }
  EXPECT_EQ(gone_calls.load(), before);
  expectExactly(stays, range(0, 20), "the reader that stays");
}
