// core/time: interpolation, and the watermark merge that makes the synchronizer's output
// independent of delivery timing.
#include <gtest/gtest.h>

#include <algorithm>
#include <random>

#include "fusion/time/align.hpp"
#include "fusion/time/interpolate.hpp"
#include "fusion/time/watermark_merge.hpp"

using namespace fusion::time;

TEST(Interpolate, LinearInsideAndRefusedOutside) {
  const Eigen::Vector3d a(0, 10, -2), b(10, 20, 2);
  const auto mid = interpolateLinear(100, a, 200, b, 150);
  ASSERT_TRUE(mid);
  EXPECT_TRUE(mid->isApprox(Eigen::Vector3d(5, 15, 0)));
  EXPECT_TRUE(interpolateLinear(100, a, 200, b, 100)->isApprox(a));
  EXPECT_TRUE(interpolateLinear(100, a, 200, b, 200)->isApprox(b));
  EXPECT_FALSE(interpolateLinear(100, a, 200, b, 99));  // no extrapolation
  EXPECT_FALSE(interpolateLinear(100, a, 200, b, 201));
  EXPECT_FALSE(interpolateLinear(200, a, 100, b, 150));  // times out of order
  EXPECT_TRUE(interpolateLinear(100, a, 100, b, 100)->isApprox(a));
}

TEST(Interpolate, SlerpTakesTheShortArc) {
  const Eigen::Quaterniond q0(Eigen::AngleAxisd(0.0, Eigen::Vector3d::UnitZ()));
  const Eigen::Quaterniond q1(Eigen::AngleAxisd(M_PI / 2, Eigen::Vector3d::UnitZ()));
  const auto mid = interpolateAttitude(0, q0, 1000, q1, 500);
  ASSERT_TRUE(mid);
  EXPECT_NEAR(Eigen::AngleAxisd(*mid).angle(), M_PI / 4, 1e-12);
  // -q1 is the same attitude: the result must be too.
  Eigen::Quaterniond neg = q1;
  neg.coeffs() *= -1;
  const auto mid2 = interpolateAttitude(0, q0, 1000, neg, 500);
  EXPECT_NEAR(std::abs(mid2->dot(*mid)), 1.0, 1e-12);
  EXPECT_FALSE(interpolateAttitude(0, q0, 1000, q1, 1001));
}

namespace {

struct Sample {
  int source;
  int64_t t;
};

// Per-source streams in order; `deliveries` interleaves them (keeping each source's order).
std::vector<Sample> streams(int sources, int per_source, std::mt19937_64& rng) {
  std::vector<Sample> all;
  std::uniform_int_distribution<int64_t> step(1, 50);
  for (int s = 0; s < sources; ++s) {
    int64_t t = 0;
    for (int i = 0; i < per_source; ++i)
      all.push_back({s, t += step(rng)});
  }
  return all;
}

std::vector<Sample> interleave(const std::vector<Sample>& all, int sources, std::mt19937_64& rng) {
  std::vector<std::vector<Sample>> per(sources);
  for (const auto& s : all)
    per[s.source].push_back(s);
  std::vector<std::size_t> next(sources, 0);
  std::vector<Sample> out;
  while (out.size() < all.size()) {
    const int s = std::uniform_int_distribution<int>(0, sources - 1)(rng);
    if (next[s] < per[s].size()) out.push_back(per[s][next[s]++]);
  }
  return out;
}

std::vector<std::pair<int64_t, int>> mergeAll(const std::vector<Sample>& deliveries, int sources,
                                              MergeConfig cfg = {}) {
  WatermarkMerger<int> m(cfg);
  for (int s = 0; s < sources; ++s)
    m.addSource("s" + std::to_string(s));
  std::vector<std::pair<int64_t, int>> out;
  int64_t now = 0;
  for (const auto& d : deliveries) {
    m.push(d.source, d.t, d.source, ++now);
    for (auto& it : m.release(now))
      out.push_back({it.t_ns, it.source});
  }
  for (auto& it : m.flush())
    out.push_back({it.t_ns, it.source});
  return out;
}

}  // namespace

TEST(WatermarkMerge, OutputDoesNotDependOnDeliveryOrder) {
  // GIVEN 4 sources with random rates (equal times across sources included)
  std::mt19937_64 rng(7);
  const auto all = streams(4, 300, rng);
  // THEN every interleaving of their deliveries gives the same, time-ordered output
  std::vector<std::pair<int64_t, int>> expected;
  for (const auto& s : all)
    expected.push_back({s.t, s.source});
  std::sort(expected.begin(), expected.end());
  for (int trial = 0; trial < 200; ++trial) {
    const auto out = mergeAll(interleave(all, 4, rng), 4);
    ASSERT_EQ(out, expected) << "trial " << trial;
  }
}

TEST(WatermarkMerge, ReorderWindowRestoresOrderWithinASource) {
  std::mt19937_64 rng(11);
  const auto all = streams(3, 200, rng);
  std::vector<std::pair<int64_t, int>> expected;
  for (const auto& s : all)
    expected.push_back({s.t, s.source});
  std::sort(expected.begin(), expected.end());
  MergeConfig cfg;
  cfg.reorder_window_ns = 1000;
  for (int trial = 0; trial < 100; ++trial) {
    auto d = interleave(all, 3, rng);
    // swap neighbours of the same source now and then (jitter within the window)
    for (std::size_t i = 0; i + 1 < d.size(); ++i)
      if (d[i].source == d[i + 1].source && rng() % 4 == 0) std::swap(d[i], d[i + 1]);
    // a reordered sample arrives after its successor: the merge must hold it until then
    ASSERT_EQ(mergeAll(d, 3, cfg), expected) << "trial " << trial;
  }
}

TEST(WatermarkMerge, DuplicateLateBackwardsAndFarFutureAreCountedAndDropped) {
  MergeConfig cfg;
  cfg.max_future_ns = 1000;
  cfg.stream.first_step_ns = 100;
  WatermarkMerger<int> m(cfg);
  const int a = m.addSource("imu"), b = m.addSource("gnss");
  using V = WatermarkMerger<int>::Verdict;
  EXPECT_EQ(m.push(a, 100, 1, 0), V::kAccepted);
  EXPECT_EQ(m.push(a, 100, 2, 0), V::kDuplicate);
  EXPECT_EQ(m.push(b, 150, 3, 0), V::kAccepted);
  EXPECT_EQ(m.push(b, 5000, 4, 0), V::kHeld);  // a jump 4850 ns ahead: held
  EXPECT_EQ(m.push(a, 200, 5, 0), V::kAccepted);
  const auto out = m.release(1);  // up to min(200, 150)
  ASSERT_EQ(out.size(), 2u);
  EXPECT_EQ(out[0].value, 1);
  EXPECT_EQ(out[1].value, 3);
  EXPECT_EQ(m.push(b, 120, 6, 2), V::kBackwards);  // behind its own watermark (and released)
  EXPECT_EQ(m.push(a, 190, 7, 2), V::kBackwards);  // behind its own watermark, no reorder window
  EXPECT_EQ(m.counters(b).far_future, 0u);
  EXPECT_EQ(m.push(b, 160, 8, 2), V::kAccepted);  // gnss goes on from its time: 5000 was wrong
  EXPECT_EQ(m.counters(a).duplicate, 1u);
  EXPECT_EQ(m.counters(a).late, 0u);
  EXPECT_EQ(m.counters(a).backwards, 1u);
  EXPECT_EQ(m.counters(b).far_future, 1u);
  EXPECT_EQ(m.counters(b).backwards, 1u);
  EXPECT_EQ(m.counters(a).accepted, 2u);
  EXPECT_EQ(m.flush().size(), 2u);
}

TEST(WatermarkMerge, ASourceAloneBackFromAGapIsConfirmedByAChainOfItsSamples) {
  MergeConfig cfg;
  cfg.stream.confirm_span_ns = 30;
  cfg.stream.confirm_count = 4;
  WatermarkMerger<int> m(cfg);
  const int g = m.addSource("gnss");
  using V = WatermarkMerger<int>::Verdict;
  for (int k = 0; k <= 10; ++k)
    EXPECT_EQ(m.push(g, k * 10, k, 0), V::kAccepted);
  EXPECT_EQ(m.push(g, 1000, 11, 0), V::kHeld);  // 900 after its time: a gap, or a bad stamp
  EXPECT_EQ(m.push(g, 1010, 12, 0), V::kHeld);
  EXPECT_EQ(m.push(g, 1020, 13, 0), V::kHeld);
  EXPECT_EQ(m.push(g, 1030, 14, 0), V::kAccepted);  // 4 samples over 30: the time moved on
  EXPECT_EQ(m.counters(g).forward_jumps, 1u);
  EXPECT_EQ(m.push(g, 999999, 15, 0), V::kHeld);    // a lone corrupt stamp
  EXPECT_EQ(m.push(g, 1040, 16, 0), V::kAccepted);  // refutes it: the stream goes on
  EXPECT_EQ(m.push(g, 1050, 17, 0), V::kAccepted);
  EXPECT_EQ(m.counters(g).far_future, 1u);
  EXPECT_EQ(m.counters(g).backwards, 0u);
  EXPECT_EQ(m.counters(g).forward_jumps, 1u);
  EXPECT_EQ(m.flush().size(), 17u);
}

// A GNSS outage while the IMU goes on: the first fix after it is corroborated by the IMU's time
// and merged, whatever the order in which the two streams' samples arrive.
TEST(WatermarkMerge, ASourceBackFromAnOutageIsMergedWhateverTheInterleaving) {
  std::vector<Sample> all;
  for (int k = 0; k < 400; ++k)
    all.push_back({0, k * 10'000'000LL + 3'000'000});  // imu 100 Hz, off any grid
  for (int k = 0; k < 40; ++k)
    if (k < 12 || k > 27) all.push_back({1, k * 100'000'000LL + 17'000'000});  // gnss, 1.6 s gap
  std::vector<std::pair<int64_t, int>> expected;
  for (const auto& s : all)
    expected.push_back({s.t, s.source});
  std::sort(expected.begin(), expected.end());
  std::mt19937_64 rng(5);
  for (int trial = 0; trial < 100; ++trial)
    ASSERT_EQ(mergeAll(interleave(all, 2, rng), 2), expected) << "trial " << trial;
}

// Stamps an attacker (or a broken driver) puts into a stream: far ahead, two of them agreeing,
// ascending faster than the stream. None moves the stream's time, so no real sample after them is
// refused as backwards or late, and every forged one is counted.
TEST(WatermarkMerge, ForgedStampsDoNotSteerTheStreamAndTheRealSamplesAllGoThrough) {
  for (int attack = 0; attack < 3; ++attack) {
    MergeConfig cfg;
    cfg.max_future_ns = 60'000'000'000;
    WatermarkMerger<int> m(cfg);
    const int imu = m.addSource("imu"), gnss = m.addSource("gnss");
    int forged = 0, real_gnss = 0, out = 0;
    for (int k = 0; k < 3000; ++k) {  // 30 s: imu 100 Hz, gnss 10 Hz
      const int64_t t = k * 10'000'000LL;
      m.push(imu, t + 1'000'000, 0, t);
      if (k % 10 == 5) {
        m.push(gnss, t - 20'000'000, 1, t);  // 20 ms latency
        ++real_gnss;
        const int64_t r = t - 20'000'000;
        if (attack == 0 && k == 505) m.push(gnss, r + 1'000'000'000'000'000, 9, t), ++forged;
        if (attack == 1 && k == 505) {  // two agreeing fixes 10^6 s ahead, 0.1 s apart
          m.push(gnss, r + 1'000'000'000'000'000, 9, t);
          m.push(gnss, r + 1'000'000'100'000'000, 9, t);
          forged += 2;
        }
        if (attack == 2 && k >= 505) {  // +0.5 s per fix, ascending: 5x the stream's rate
          m.push(gnss, 5'050'000'000LL + (k - 505) / 10 * 500'000'000LL + 500'000'000, 9, t);
          ++forged;
        }
      }
      for (auto& it : m.release(t))
        out += it.value == 9 ? 1000000 : 1;
    }
    for (auto& it : m.flush())
      out += it.value == 9 ? 1000000 : 1;
    SCOPED_TRACE("attack " + std::to_string(attack));
    EXPECT_EQ(m.counters(gnss).far_future, static_cast<uint64_t>(forged));
    EXPECT_EQ(m.counters(gnss).backwards, 0u);
    EXPECT_EQ(m.counters(gnss).late, 0u);
    EXPECT_EQ(m.counters(gnss).accepted, static_cast<uint64_t>(real_gnss));
    EXPECT_EQ(out, 3000 + real_gnss);  // every real sample, no forged one
  }
}

// A flood of held stamps costs bounded memory: beyond max_held the oldest are refused.
TEST(WatermarkMerge, HeldJumpsAreBounded) {
  MergeConfig cfg;
  cfg.stream.max_held = 100;
  WatermarkMerger<int> m(cfg);
  const int a = m.addSource("imu"), b = m.addSource("mag");
  m.push(a, 0, 0, 0);
  for (int k = 0; k < 4; ++k)  // three intervals: the step is learnt
    m.push(b, k * 10, 0, 0);
  m.push(a, 10, 0, 0);
  for (int i = 0; i < 10000; ++i)
    m.push(b, 5'000'000'000LL + i, 0, 0);  // 5 s ahead of everything, ascending
  EXPECT_EQ(m.counters(b).held, 100u);
  EXPECT_EQ(m.counters(b).far_future, 9900u);
  m.flush();
  EXPECT_EQ(m.counters(b).far_future, 10000u);
}

TEST(WatermarkMerge, SilentSourceStopsHoldingTheOthersAndRejoinsLate) {
  MergeConfig cfg;
  cfg.silence_timeout_ns = 100;
  WatermarkMerger<int> m(cfg);
  const int imu = m.addSource("imu"), gnss = m.addSource("gnss");
  m.push(gnss, 10, 0, 0);
  for (int i = 1; i <= 5; ++i)
    m.push(imu, i * 10, i, i);
  EXPECT_EQ(m.release(5).size(), 2u);  // gnss and imu at t = 10; the rest waits for gnss
  EXPECT_FALSE(m.counters(gnss).silent);
  for (int i = 6; i <= 20; ++i)
    m.push(imu, i * 10, i, 100 + i);
  const auto out = m.release(120);  // gnss unheard for 120 >= 100 ns: no longer waited for
  EXPECT_TRUE(m.counters(gnss).silent);
  EXPECT_EQ(out.size(), 19u);
  // It comes back with a stale sample (late) and then a fresh one, and holds the others again.
  using V = WatermarkMerger<int>::Verdict;
  EXPECT_EQ(m.push(gnss, 150, 0, 130), V::kLate);
  EXPECT_FALSE(m.counters(gnss).silent);
  EXPECT_EQ(m.push(gnss, 210, 0, 131), V::kAccepted);
  m.push(imu, 220, 22, 132);
  const auto after = m.release(132);
  ASSERT_EQ(after.size(), 1u);  // gnss at 210; imu 220 waits for gnss to pass 220
  EXPECT_EQ(after[0].source, gnss);
}

// A data-paced source (replay as fast as possible) whose driver thread is starved: held while
// its writer is alive, it holds the others however long nothing arrives, so nothing is dropped
// as late and the output is the same as on an idle machine; once its writer is gone (end of
// stream) it holds nothing, without waiting out any timeout.
TEST(WatermarkMerge, HeldSourceIsWaitedForWhileItsWriterLivesAndEndsWithIt) {
  MergeConfig cfg;
  cfg.silence_timeout_ns = 100;
  cfg.silent_holdback_ns = 50;
  WatermarkMerger<int> m(cfg);
  const int imu = m.addSource("imu"), gnss = m.addSource("gnss");
  m.setHeld(gnss, true);
  // Held, but no writer matched yet: the arrival bound still applies (a writer that never
  // appears cannot stall the merge for ever).
  EXPECT_TRUE(m.release(0).empty());  // the start of the arrival clock
  m.push(imu, 10, 1, 90);
  EXPECT_TRUE(m.release(100).empty());  // silent, but the holdback keeps imu 10 (10 - 50 < 10)
  EXPECT_TRUE(m.counters(gnss).silent);
  m.writerAlive(gnss);
  m.push(gnss, 20, 0, 101);
  for (int i = 2; i <= 40; ++i)
    m.push(imu, i * 10, i, 9'990);
  // Starved for 10'000 ns of arrival time: still waited for, the imu is held at gnss's 20.
  const auto held = m.release(10'000);
  EXPECT_FALSE(m.counters(gnss).silent);
  ASSERT_EQ(held.size(), 3u);  // imu 10, imu 20 and gnss 20 (source order breaks the tie)
  EXPECT_EQ(held[2].source, gnss);
  using V = WatermarkMerger<int>::Verdict;
  EXPECT_EQ(m.push(gnss, 250, 0, 10'001), V::kAccepted);  // nothing of it is late
  EXPECT_EQ(m.release(10'001).size(), 24u);               // imu 30..250 and gnss 250
  m.writerGone(gnss);
  EXPECT_TRUE(m.counters(gnss).ended);
  const auto rest = m.release(10'002);  // not waited for, no holdback
  EXPECT_EQ(rest.size(), 15u);
  EXPECT_EQ(rest.back().t_ns, 400);
  EXPECT_EQ(m.counters(gnss).late, 0u);
  // A new writer's sample reopens it.
  m.push(gnss, 410, 0, 10'003);
  EXPECT_FALSE(m.counters(gnss).ended);
  m.push(imu, 420, 42, 10'003);
  EXPECT_EQ(m.release(10'003).size(), 1u);
}

// Not held (real time): the same starvation gives the source up after the timeout.
TEST(WatermarkMerge, UnheldSourceWithALiveWriterIsGivenUpAfterTheTimeout) {
  MergeConfig cfg;
  cfg.silence_timeout_ns = 100;
  WatermarkMerger<int> m(cfg);
  const int imu = m.addSource("imu"), gnss = m.addSource("gnss");
  m.writerAlive(gnss);
  m.push(gnss, 20, 0, 0);
  for (int i = 1; i <= 40; ++i)
    m.push(imu, i * 10, i, 0);
  EXPECT_EQ(m.release(10'000).size(), 41u);
  EXPECT_TRUE(m.counters(gnss).silent);
  using V = WatermarkMerger<int>::Verdict;
  EXPECT_EQ(m.push(gnss, 250, 0, 10'001), V::kLate);
}

TEST(WatermarkMerge, SourceThatNeverStartedIsWaitedForOneTimeout) {
  MergeConfig cfg;
  cfg.silence_timeout_ns = 50;
  WatermarkMerger<int> m(cfg);
  const int imu = m.addSource("imu");
  m.addSource("mag");
  m.push(imu, 10, 1, 0);
  EXPECT_TRUE(m.release(0).empty());  // mag may still come
  EXPECT_TRUE(m.release(49).empty());
  EXPECT_EQ(m.release(50).size(), 1u);
  MergeConfig bad;
  bad.reorder_window_ns = -1;
  EXPECT_THROW(WatermarkMerger<int>{bad}, std::invalid_argument);
}

// The aligner downstream of the merge: a linear signal is interpolated exactly at the reference
// times, gaps are not bridged, and merge + align give the same output for any delivery order.
TEST(Aligner, InterpolatesALinearSignalAtReferenceTimesWhateverTheDeliveryOrder) {
  using fusion::time::Aligner;
  auto lerp = [](const double& a, const double& b, double f) { return a + (b - a) * f; };
  auto run = [&](std::mt19937_64* shuffle) {
    struct In {
      int64_t t;
      int source;
      double v;
      int64_t arrive;
    };
    std::vector<In> in;
    for (int64_t t = 0; t <= 1'000'000'000; t += 10'000'000)
      in.push_back({t, 0, 0.0, t});  // ref 100 Hz
    for (int64_t t = 0; t <= 1'000'000'000; t += 30'000'000)
      if (t < 400'000'000 || t > 700'000'000) in.push_back({t, 1, 2.0 * t * 1e-9 + 1.0, t});  // gap
    if (shuffle)
      for (auto& i : in)
        i.arrive += std::uniform_int_distribution<int64_t>(0, 50'000'000)(*shuffle);
    std::stable_sort(in.begin(), in.end(),
                     [](const In& a, const In& b) { return a.arrive < b.arrive; });
    fusion::time::MergeConfig cfg;
    cfg.reorder_window_ns = 60'000'000;
    WatermarkMerger<double> m(cfg);
    m.addSource("imu");
    m.addSource("mag");
    Aligner<double> al(0, {1}, 100'000'000, lerp);
    std::vector<std::tuple<int64_t, int, double, bool>> out;
    auto take = [&](std::vector<Aligner<double>::Sample> v) {
      for (auto& s : v)
        out.emplace_back(s.t_ns, s.source, s.value, s.interpolated);
    };
    for (const auto& i : in) {
      m.push(i.source, i.t, i.v, i.arrive);
      for (auto& r : m.release(i.arrive))
        take(al.push(r.t_ns, r.source, r.value));
    }
    for (auto& r : m.flush())
      take(al.push(r.t_ns, r.source, r.value));
    take(al.flush());
    return std::make_pair(out, al.counters(1));
  };
  const auto [ordered, c] = run(nullptr);
  int interpolated = 0;
  int64_t prev = -1;
  for (const auto& [t, src, v, interp] : ordered) {
    EXPECT_GE(t, prev);  // time order
    prev = t;
    EXPECT_NE(src == 1, !interp);  // the mag's own samples are consumed, only interpolations
    if (interp) {
      ++interpolated;
      EXPECT_NEAR(v, 2.0 * t * 1e-9 + 1.0, 1e-12);
    }
  }
  // 101 references, mag samples every 30 ms but none between 390 and 720 ms (max_gap 100 ms).
  // Unaligned: t = 0 (the mag sample at 0 follows the reference at 0 in the tie order, so there
  // is no "before"), 400..610 ms (the merged stream got 100 ms past them before any "after"
  // came: 22), and 1000 ms (after the last mag sample at 990 ms). Gap: 620..720 ms (11), whose
  // "after" (720) came in time but lies 330 ms from the "before" (390).
  EXPECT_EQ(c.unaligned, 24u);
  EXPECT_EQ(c.gap, 11u);
  EXPECT_EQ(interpolated, 101 - 24 - 11);
  std::mt19937_64 rng(5);
  for (int trial = 0; trial < 20; ++trial)
    ASSERT_EQ(run(&rng).first, ordered) << "trial " << trial;
}

// A source back from silence with latency: with a hold-back its first sample is merged.
TEST(WatermarkMerge, SilentHoldbackLetsALateRejoiningSampleIn) {
  for (int64_t holdback : {int64_t{0}, int64_t{200}}) {
    MergeConfig cfg;
    cfg.silence_timeout_ns = 1000;
    cfg.silent_holdback_ns = holdback;
    WatermarkMerger<int> m(cfg);
    const int imu = m.addSource("imu"), gnss = m.addSource("gnss");
    m.push(gnss, 0, 0, 0);
    for (int64_t t = 10; t <= 3000; t += 10) {
      m.push(imu, t, 1, t);  // arrival clock = sample time; gnss silent from 0
      m.release(t);
    }
    // gnss comes back with its sample of t = 2900 (100 ns of latency)
    using V = WatermarkMerger<int>::Verdict;
    EXPECT_EQ(m.push(gnss, 2900, 2, 3000), holdback ? V::kAccepted : V::kLate) << holdback;
  }
}

// The stream time alone (as nav_now and the recorder use it, beside the merge).
TEST(StreamTime, AJumpIsHeldUntilTheVehicleReachesItAndOldStampsDoNotRefuteIt) {
  using ST = fusion::time::StreamTime<int>;
  ST st;
  std::vector<ST::Sample> out;
  for (int k = 0; k < 50; ++k)
    EXPECT_EQ(st.push(k * 10'000'000LL, k, 0, out), ST::Verdict::kRegular);  // 100 Hz
  EXPECT_EQ(st.step(), 25'000'000);  // two and a half intervals
  out.clear();
  // a 2 s gap: held while the vehicle's time (another stream) is behind it
  EXPECT_EQ(st.push(2'500'000'000, 100, 500'000'000, out), ST::Verdict::kHeld);
  EXPECT_EQ(st.push(2'510'000'000, 101, 500'000'000, out), ST::Verdict::kHeld);
  // an old stamp (a replayed or forged one) is no evidence that the stream went on
  EXPECT_EQ(st.push(100'000'000, 7, 600'000'000, out), ST::Verdict::kRegular);
  ASSERT_EQ(out.size(), 1u);
  EXPECT_EQ(st.held(), 2u);
  out.clear();
  st.corroborate(2'505'000'000, out);  // the other stream reached the first one: the jump,
  ASSERT_EQ(out.size(), 2u);           // and the sample that follows it on its new time
  EXPECT_EQ(out[0].value, 100);
  EXPECT_EQ(out[1].value, 101);
  EXPECT_EQ(st.counters().jumps, 1u);
  EXPECT_EQ(st.time(), 2'510'000'000);
  EXPECT_EQ(st.counters().refused, 0u);
  // far beyond the vehicle: refused at once; a forged pair ahead: refuted by the next real one
  out.clear();
  EXPECT_EQ(st.push(5'000'000'000'000, 9, 2'600'000'000, out), ST::Verdict::kHeld);
  EXPECT_EQ(st.push(5'000'100'000'000, 9, 2'600'000'000, out), ST::Verdict::kHeld);
  EXPECT_EQ(st.push(2'520'000'000, 102, 2'600'000'000, out), ST::Verdict::kRegular);
  EXPECT_EQ(st.counters().refuted, 2u);
  EXPECT_EQ(st.held(), 0u);
}

TEST(StreamTime, AloneAJumpNeedsAChainOfConsistentSamplesAndABurstOfTwoDoesNotDo) {
  using ST = fusion::time::StreamTime<int>;
  fusion::time::StreamTimeConfig c;
  c.confirm_span_ns = 1'000'000'000;
  c.confirm_count = 5;
  ST st(c);
  std::vector<ST::Sample> out;
  for (int k = 0; k < 20; ++k)
    st.push(k * 100'000'000LL, k, ST::kUnknown, out);
  out.clear();
  st.push(1'000'000'000'000'000, 9, ST::kUnknown, out);
  st.push(1'000'000'100'000'000, 9, ST::kUnknown, out);
  EXPECT_TRUE(out.empty());
  st.push(2'000'000'000, 20, ST::kUnknown, out);  // the real stream: refutes them
  EXPECT_EQ(st.counters().refuted, 2u);
  out.clear();
  for (int k = 0; k <= 10; ++k)  // a real 10 s gap, then 1 s of samples: confirmed
    st.push(12'000'000'000 + k * 100'000'000LL, k, ST::kUnknown, out);
  EXPECT_EQ(out.size(), 11u);
  EXPECT_EQ(st.counters().jumps, 1u);
  EXPECT_EQ(st.time(), 13'000'000'000);
}
