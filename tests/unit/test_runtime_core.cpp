// The runtime's middleware-free parts: strand, timers on a sample clock, schema values.
#include <gtest/gtest.h>
#include <time.h>

#include <array>
#include <atomic>
#include <chrono>
#include <functional>
#include <memory>
#include <stdexcept>
#include <string>
#include <thread>
#include <vector>

#include "fusion/runtime/clock.hpp"
#include "fusion/runtime/log.hpp"
#include "fusion/runtime/participant.hpp"
#include "fusion/runtime/schema.hpp"
#include "fusion/runtime/strand.hpp"
#include "fusion/runtime/task.hpp"
#include "fusion/runtime/timer.hpp"

using namespace fusion::runtime;

TEST(Strand, NeverRunsTwoTasksAtOnceAcrossThreads) {
  Strand strand;
  std::atomic<int> inside{0}, max_inside{0};
  long count = 0;  // unprotected on purpose: the strand is the protection
  auto task = [&] {
    const int now = ++inside;
    max_inside = std::max(max_inside.load(), now);
    ++count;
    std::this_thread::yield();
    --inside;
  };
  std::vector<std::thread> threads;
  for (int t = 0; t < 4; ++t)
    threads.emplace_back([&] {
      for (int i = 0; i < 20000; ++i)
        strand.post(task);
    });
  for (auto& th : threads)
    th.join();
  strand.sync();
  strand.close();
  EXPECT_EQ(max_inside.load(), 1);
  EXPECT_EQ(count, 80000);
}

TEST(Strand, NestedPostIsQueuedNotReentrant) {
  Strand strand;
  std::vector<int> order;
  strand.post([&] {
    order.push_back(1);
    strand.post([&] { order.push_back(3); });  // e.g. a sample published back to ourselves
    order.push_back(2);
  });
  strand.sync();  // the first task, which posted the third
  strand.sync();  // the third
  EXPECT_EQ(order, (std::vector<int>{1, 2, 3}));
}

TEST(Strand, HeldUntilReleasedAndClosedRefuses) {
  Strand strand({}, /*held=*/true);
  int runs = 0;
  strand.post([&] { ++runs; });
  strand.post([&] { ++runs; });
  strand.sync();  // returns at once while held
  EXPECT_EQ(runs, 0);
  strand.release();
  strand.sync();
  EXPECT_EQ(runs, 2);
  strand.close();
  EXPECT_FALSE(strand.post([&] { ++runs; }));
  EXPECT_EQ(runs, 2);
}

TEST(Strand, ExceptionsAreCaughtAndReported) {
  std::string seen;
  Strand strand([&](const char* what) { seen = what; });
  strand.post([] { throw std::runtime_error("boom"); });
  int after = 0;
  strand.post([&] { ++after; });
  strand.sync();
  EXPECT_EQ(seen, "boom");
  EXPECT_EQ(strand.failures(), 1);
  EXPECT_EQ(after, 1);
}

TEST(WorkerStrand, RunsEveryTaskInOrderOnItsOwnThreadNeverTwoAtOnce) {
  // GIVEN a worker strand fed by four threads
  Strand strand({}, StrandOptions{false, 0, "w"});
  std::atomic<int> inside{0}, max_inside{0};
  std::atomic<bool> on_poster{false};
  std::vector<std::vector<int>> seen(4);  // per poster, in the order the strand ran them
  std::vector<std::thread::id> posters(4);
  std::vector<std::thread> threads;
  for (int t = 0; t < 4; ++t)
    threads.emplace_back([&, t] {
      posters[t] = std::this_thread::get_id();
      for (int i = 0; i < 5000; ++i)
        strand.post([&, t, i] {
          const int now = ++inside;
          max_inside = std::max(max_inside.load(), now);
          for (const auto& id : posters)
            if (id == std::this_thread::get_id()) on_poster = true;
          seen[t].push_back(i);
          --inside;
        });
    });
  for (auto& th : threads)
    th.join();
  // WHEN every task posted so far has run
  strand.sync();
  // THEN one at a time, each poster's tasks in its order, none on a posting thread
  EXPECT_EQ(max_inside.load(), 1);
  EXPECT_FALSE(on_poster.load());
  for (const auto& v : seen) {
    ASSERT_EQ(v.size(), 5000u);
    for (int i = 0; i < 5000; ++i)
      ASSERT_EQ(v[i], i);
  }
  strand.close();
  EXPECT_FALSE(strand.post([] {}));
}

TEST(WorkerStrand, HeldUntilReleasedThenCaughtExceptionsDoNotStopIt) {
  std::string seen;
  Strand strand([&](const char* what) { seen = what; }, StrandOptions{true, 0, "w"});
  std::atomic<int> runs{0};
  strand.post([&] { ++runs; });
  strand.post([] { throw std::runtime_error("boom"); });
  strand.post([&] { ++runs; });
  strand.sync();  // held: returns at once, nothing ran
  EXPECT_EQ(runs.load(), 0);
  EXPECT_FALSE(strand.busy());
  strand.release();
  strand.sync();
  EXPECT_EQ(runs.load(), 2);
  EXPECT_EQ(seen, "boom");
  EXPECT_EQ(strand.failures(), 1);
}

TEST(WorkerStrand, AFullQueueHoldsBackAPublisherInItsScopeButNeverAPlainPoster) {
  // GIVEN a slow consumer with a queue limit of 8
  Strand slow({}, StrandOptions{false, 8, "slow"});
  std::atomic<int> ran{0};
  std::atomic<int> max_queued{0};
  std::atomic<int> posted{0};
  auto task = [&] {
    std::this_thread::sleep_for(std::chrono::microseconds(200));
    ++ran;
  };
  // WHEN a producer posts 400 tasks, each in a BackpressureScope (as Publisher::publish does)
  for (int i = 0; i < 400; ++i) {
    {
      BackpressureScope scope;
      slow.post(task);
      ++posted;
    }
    max_queued = std::max(max_queued.load(), posted.load() - ran.load());
  }
  // THEN the queue never grew past the limit (plus the one running)
  EXPECT_LE(max_queued.load(), 9);
  // AND a poster outside any scope (a DDS thread) is never held: 400 at once
  for (int i = 0; i < 400; ++i)
    slow.post(task);
  EXPECT_GT(400 + 400 - ran.load(), 100);
  slow.sync();
  EXPECT_EQ(ran.load(), 800);
  EXPECT_EQ(slow.stalls(), 0);
}

TEST(WorkerStrand, TwoFullStrandsFeedingEachOtherDoNotDeadlock) {
  // GIVEN two strands with a limit of 4 whose tasks each post to the other (the master's reset
  // command to a local filter whose estimates feed the master)
  Strand a({}, StrandOptions{false, 4, "a"});
  Strand b({}, StrandOptions{false, 4, "b"});
  std::atomic<int> hops{0};
  std::function<void(Strand&, Strand&, int)> bounce = [&](Strand& self, Strand& other, int left) {
    ++hops;
    if (left == 0) return;
    for (int k = 0; k < 3; ++k) {
      BackpressureScope scope;
      other.post([&, left] { bounce(other, self, left - 1); });
    }
    (void)self;
  };
  // WHEN both are flooded at once
  for (int i = 0; i < 20; ++i) {
    a.post([&] { bounce(a, b, 5); });
    b.post([&] { bounce(b, a, 5); });
  }
  // THEN everything runs (3^0 + ... + 3^5 = 364 per seed), with no 10 s stall
  const auto end = std::chrono::steady_clock::now() + std::chrono::seconds(60);
  while (hops.load() < 40 * 364 && std::chrono::steady_clock::now() < end)
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  EXPECT_EQ(hops.load(), 40 * 364);
  EXPECT_EQ(a.stalls() + b.stalls(), 0);
  a.close();
  b.close();
}

TEST(WorkerStrand, StrandsOfOneExecutorShareItsThreadAndNeverWaitForEachOther) {
  // GIVEN two strands on one executor (the components of one node), the second with a queue
  // limit of 4
  Executor executor("node");
  Strand producer({}, StrandOptions{false, 4, "producer", &executor});
  Strand consumer({}, StrandOptions{false, 4, "consumer", &executor});
  std::thread::id producer_thread, consumer_thread;
  std::vector<int> got;
  // WHEN a task of the first publishes 1000 samples to the second (in a BackpressureScope, as
  // Publisher::publish does): waiting there for room would wait for its own thread
  producer.post([&] {
    producer_thread = std::this_thread::get_id();
    for (int i = 0; i < 1000; ++i) {
      BackpressureScope scope;
      consumer.post([&, i] {
        consumer_thread = std::this_thread::get_id();
        got.push_back(i);
      });
    }
  });
  producer.sync();
  consumer.sync();
  // THEN it did not wait (no stall), and the second ran every sample in order on the same thread
  ASSERT_EQ(got.size(), 1000u);
  for (int i = 0; i < 1000; ++i)
    ASSERT_EQ(got[i], i);
  EXPECT_EQ(producer_thread, consumer_thread);
  EXPECT_NE(producer_thread, std::this_thread::get_id());
  EXPECT_EQ(consumer.stalls(), 0);
  producer.close();
  consumer.close();
}

// The executor charges each strand the CPU its tasks used (one clock read per batch): a strand
// that spins gets its CPU, one that only sleeps gets next to none.
TEST(WorkerStrand, EachStrandIsChargedTheCpuTimeOfItsOwnTasks) {
  Executor executor("cpu");
  Strand busy({}, StrandOptions{false, 0, "busy", &executor});
  Strand idle({}, StrandOptions{false, 0, "idle", &executor});
  for (int i = 0; i < 20; ++i) {
    busy.post([] {  // 5 ms of this thread's CPU time, however loaded the machine
      auto cpu = [] {
        timespec ts{};
        clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
        return static_cast<double>(ts.tv_sec) + static_cast<double>(ts.tv_nsec) * 1e-9;
      };
      const double end = cpu() + 0.005;
      volatile double x = 0;
      while (cpu() < end)
        x = x + 1;
    });
    idle.post([] { std::this_thread::sleep_for(std::chrono::milliseconds(5)); });
  }
  busy.sync();
  idle.sync();
  // 20 x 5 ms of CPU; sleeping costs microseconds.
  EXPECT_GE(busy.cpuSeconds(), 0.1) << busy.cpuSeconds();
  EXPECT_LT(idle.cpuSeconds(), 0.02) << idle.cpuSeconds();
  EXPECT_LT(idle.cpuSeconds(), busy.cpuSeconds() / 5);
  busy.close();
  idle.close();
}

// A task holds small callables inline and large ones on the heap; either way it runs once per
// call, moves without copying what it captured, and destroys that exactly once.
TEST(Task, SmallAndLargeCallablesRunMoveAndAreDestroyedOnce) {
  struct Counted {
    int* alive;
    explicit Counted(int* a) : alive(a) { ++*alive; }
    Counted(Counted&& o) noexcept : alive(o.alive) { ++*alive; }
    Counted(const Counted&) = delete;
    ~Counted() { --*alive; }
  };
  int alive = 0, calls = 0;
  {
    auto token = std::make_shared<Counted>(&alive);
    Task small([token, &calls] { ++calls; });
    std::array<char, 200> big_payload{};
    big_payload[0] = 1;
    Task big([c = Counted(&alive), big_payload, &calls] { calls += big_payload[0]; });
    token.reset();
    EXPECT_EQ(alive, 2);  // the shared one held by `small`, the one inside `big`
    Task moved_small = std::move(small);
    Task moved_big = std::move(big);
    EXPECT_FALSE(small);
    EXPECT_FALSE(big);
    EXPECT_EQ(alive, 2) << "a move copied or lost a capture";
    moved_small();
    moved_big();
    moved_big();
    EXPECT_EQ(calls, 3);
    moved_big = nullptr;
    EXPECT_EQ(alive, 1);
  }
  EXPECT_EQ(alive, 0) << "a capture outlived its task";
}

// An executor of two threads runs two strands at once (a task of one waits for a task of the
// other, which only a second thread can run), and never one strand's tasks two at a time.
TEST(WorkerStrand, AnExecutorOfTwoThreadsRunsTwoStrandsAtOnceEachOneAtATime) {
  Executor executor("pool", 2);
  ASSERT_EQ(executor.threads(), 2);
  Strand a({}, StrandOptions{false, 0, "a", &executor});
  Strand b({}, StrandOptions{false, 0, "b", &executor});
  std::atomic<bool> b_ran{false}, a_saw_b{false};
  std::atomic<int> inside_b{0}, overlaps{0};
  a.post([&] {
    const auto end = std::chrono::steady_clock::now() + std::chrono::seconds(10);
    while (!b_ran.load() && std::chrono::steady_clock::now() < end)
      std::this_thread::yield();
    a_saw_b = b_ran.load();
  });
  // A backlog (more ready than awake) wakes the second thread: post b's tasks after a runs.
  std::this_thread::sleep_for(std::chrono::milliseconds(20));
  for (int i = 0; i < 200; ++i)
    b.post([&] {
      if (inside_b.fetch_add(1) != 0) ++overlaps;
      b_ran = true;
      inside_b.fetch_sub(1);
    });
  a.sync();
  b.sync();
  EXPECT_TRUE(a_saw_b.load()) << "the second thread never ran b while a's task waited";
  EXPECT_EQ(overlaps.load(), 0) << "two of b's tasks ran at once";
  a.close();
  b.close();
}

TEST(TimerService, SampleClockTicksOnAWorkerStrandHaveRunWhenPollReturns) {
  ManualClock clock(0);
  TimerService timers(clock);
  Strand strand({}, StrandOptions{false, 0, "w"});
  std::vector<int64_t> at;  // written by the worker, read after poll() returned
  timers.every(10, strand, [&] { at.push_back(clock.now_ns()); });
  for (int64_t t = 5; t <= 40; t += 5) {
    clock.advanceTo(t);
    timers.poll();
  }
  EXPECT_EQ(at, (std::vector<int64_t>{10, 20, 30, 40}));
  strand.close();
}

TEST(TimerService, SampleClockFiresEveryTickInOrder) {
  ManualClock clock(0);
  TimerService timers(clock);
  Strand strand;
  std::vector<std::pair<char, int64_t>> fired;
  timers.every(10, strand, [&] { fired.push_back({'a', clock.now_ns()}); });
  timers.every(25, strand, [&] { fired.push_back({'b', clock.now_ns()}); });
  clock.advanceTo(9);
  timers.poll();
  EXPECT_TRUE(fired.empty());
  clock.advanceTo(50);
  timers.poll();
  // a at 10, 20, 30, 40, 50 and b at 25, 50: in due order, none skipped
  std::string seq;
  for (auto& f : fired)
    seq += f.first;
  EXPECT_EQ(seq, "aabaaab");
  EXPECT_EQ(timers.skipped(), 0);
}

TEST(TimerService, CancelStopsFurtherTicks) {
  ManualClock clock(0);
  TimerService timers(clock);
  Strand strand;
  int n = 0;
  const auto id = timers.every(10, strand, [&] { ++n; });
  clock.advanceTo(30);
  timers.poll();
  timers.cancel(id);
  clock.advanceTo(100);
  timers.poll();
  EXPECT_EQ(n, 3);
  EXPECT_THROW(timers.every(0, strand, [] {}), std::invalid_argument);
}

TEST(TimerService, WallClockTicks) {
  WallClock clock;
  TimerService timers(clock);
  Strand strand;
  std::atomic<int> n{0};
  timers.every(2000000, strand, [&] { ++n; });  // 2 ms
  const auto end = std::chrono::steady_clock::now() + std::chrono::seconds(5);
  while (n < 5 && std::chrono::steady_clock::now() < end)
    std::this_thread::sleep_for(std::chrono::milliseconds(1));
  EXPECT_GE(n.load(), 5);
}

TEST(ManualClock, NeverGoesBackwards) {
  ManualClock c(100);
  c.advanceTo(50);
  EXPECT_EQ(c.now_ns(), 100);
  c.advanceTo(150);
  EXPECT_EQ(c.now_ns(), 150);
}

TEST(Params, TypedAccessAndProgrammingErrors) {
  Params p({{"rate_hz", 10.0}, {"n", int64_t{3}}, {"name", std::string("x")}});
  EXPECT_EQ(p.getDouble("rate_hz"), 10.0);
  EXPECT_EQ(p.getDouble("n"), 3.0);  // int converts to double
  EXPECT_EQ(p.getInt("n"), 3);
  EXPECT_THROW(p.getInt("rate_hz"), std::logic_error);
  EXPECT_THROW(p.getDouble("missing"), std::logic_error);
  EXPECT_EQ(formatParamValue(ParamValue(std::vector<double>{1, 2.5})), "[1, 2.5]");
}

TEST(Participant, BadTransportSettingsAreRefusedWithTheReason) {
  // Each is refused before any DDS entity exists (no traffic).
  auto what = [](int domain, TransportConfig t) {
    try {
      Participant p(domain, t, "bad");
    } catch (const DdsError& e) {
      return std::string(e.what());
    }
    return std::string("created");
  };
  EXPECT_EQ(what(300, {}),
            "domain id must be in 0..232 (ports are 7400 + 250 * domain + ...), got 300");
  TransportConfig t;
  t.interfaces = {"eth0"};
  EXPECT_EQ(what(1, t), "transport interface 'eth0' is not an IPv4 address");
  t = {};
  t.initial_peers = {"localhost"};
  EXPECT_EQ(what(1, t), "initial peer 'localhost' is not an IPv4 address");
  t = {};
  t.interfaces.clear();
  EXPECT_EQ(what(1, t), "transport needs at least one UDP interface (e.g. 127.0.0.1)");
  t = {};
  t.discovery_server = "127.0.0.1";
  EXPECT_EQ(what(1, t), "discovery_server must be ip:port, got '127.0.0.1'");
}

// Log observers (the live view's feed of warnings): told warnings and errors, not info; what an
// observer logs itself is not told again; removed, not told any more.
TEST(Log, ObserversAreToldWarningsAndErrorsOnly) {
  std::vector<std::string> seen;
  fusion::runtime::Logger log("test/observer");
  const int h = fusion::runtime::addLogObserver(
      [&](fusion::runtime::LogLevel, const std::string& tag, const std::string& text) {
        seen.push_back(tag + ": " + text);
        log.warn("from the observer");  // printed, not told again
      });
  log.info("an info");
  log.warn("a warning ", 3);
  log.error("an error");
  fusion::runtime::removeLogObserver(h);
  log.warn("after removal");
  EXPECT_EQ(seen,
            (std::vector<std::string>{"test/observer: a warning 3", "test/observer: an error"}));
}
