// core/ins LocalFilter, the ins_filter's decisions without DDS: a vehicle at rest with its IMU on
// a jittered clock off every grid (100 Hz + 0.37 ms, +-1 ms jitter) and fixes 3.1 ms off the
// IMU's samples. The outputs land on the exact publication grid; a fusion-reset master's commands
// give the same estimates in whatever order they arrive among the samples; a silent master, a
// silent receiver, a late measurement and a filter that never aligned are each reported.
#include <gtest/gtest.h>

#include <cmath>
#include <map>
#include <random>
#include <string>
#include <vector>

#include "fusion/ins/local_filter.hpp"
#include "fusion/nav/rotation.hpp"

namespace fi = fusion::ins;
namespace fn = fusion::nav;
using fn::Vec3;

namespace {

constexpr double kDeg = M_PI / 180;
const fn::wgs84::Geodetic kPos = fn::wgs84::fromDegrees(40.1, -105.15, 1600);

int64_t ns(double t) {
  return std::llround(t * 1e9);
}

// What the filter told its host.
struct Host : fi::LocalFilterHost {
  struct Out {
    int64_t t;
    bool estimate;
    fn::NavEstimate e;
  };
  const fi::LocalFilter* filter = nullptr;
  std::vector<Out> out;
  std::vector<std::string> infos, warns;
  std::map<std::string, int64_t> counters;
  std::map<std::string, std::string> problems;
  std::vector<std::string> silent;
  int statuses = 0;
  void estimate(int64_t t) override { out.push_back({t, true, fn::estimateOf(filter->ekf(), t)}); }
  void noEstimate(int64_t t) override { out.push_back({t, false, {}}); }
  void status(int64_t, uint8_t, const std::string&, const fn::MeasurementResult*) override {
    ++statuses;
  }
  void record(const fn::SmootherRecord&) override {}
  void info(const std::string& s) override { infos.push_back(s); }
  void warn(const std::string& s) override { warns.push_back(s); }
  int64_t& counter(const std::string& n) override { return counters[n]; }
  void setProblem(const std::string& k, const std::string& t) override { problems[k] = t; }
  void clearProblem(const std::string& k) override { problems.erase(k); }
  void silentAiding(const std::string& w) override { silent.push_back(w); }
  int64_t count(const std::string& n) const {
    const auto i = counters.find(n);
    return i == counters.end() ? 0 : i->second;
  }
};

fi::LocalFilterConfig config() {
  fi::LocalFilterConfig c;
  c.use_gnss = true;
  c.alignment.heading_source = fn::HeadingSource::kGiven;
  c.alignment.given_heading_rad = 30 * kDeg;
  c.alignment.still_s = 5;
  c.given_position = kPos;
  c.publish_period_ns = 100'000'000;
  c.aiding_timeout_ns = 2'000'000'000;
  return c;
}

// The ordered stream of a vehicle at rest: IMU samples and fixes (every 20th IMU interval,
// 3.1 ms after an IMU sample), fixes only while `fix_until` (s) is not passed.
std::vector<fi::Sample> stream(double seconds, unsigned seed, double fix_until = 1e9) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> jitter(-0.001, 0.001);
  std::normal_distribution<double> n(0, 1);
  const fn::Quat q = fn::quaternionFromEuler({30 * kDeg, 1 * kDeg, -2 * kDeg});
  const fn::Mat3 C_bn = q.toRotationMatrix().transpose();
  std::vector<fi::Sample> out;
  for (int k = 0; 0.01 * k < seconds; ++k) {
    fi::Sample s;
    s.kind = fi::Sample::Kind::kImu;
    s.t_ns = ns(0.00037 + 0.01 * k + jitter(rng));
    s.imu.w_ib_b = C_bn * fn::earthRateNed(kPos.lat_rad) + 1e-4 * Vec3(n(rng), n(rng), n(rng));
    s.imu.f_b =
        -C_bn * fn::wgs84::gravityNed(kPos.lat_rad, kPos.h_m) + 1e-3 * Vec3(n(rng), n(rng), n(rng));
    s.gyro_variance = std::pow(8.7e-5, 2) * 100;
    s.accel_variance = std::pow(6e-4, 2) * 100;
    out.push_back(s);
    const double tf = 0.00037 + 0.01 * k + 0.0031;
    if (k % 20 == 0 && tf < fix_until) {
      fi::Sample f;
      f.kind = fi::Sample::Kind::kGnss;
      f.t_ns = ns(tf);
      f.fix.lat_deg = kPos.lat_rad / kDeg + 1e-6 * n(rng);
      f.fix.lon_deg = kPos.lon_rad / kDeg + 1e-6 * n(rng);
      f.fix.alt_m = kPos.h_m + 0.1 * n(rng);
      f.fix.position_covariance_ned = fn::Mat3::Identity();
      f.fix.velocity_covariance_ned = 0.01 * fn::Mat3::Identity();
      out.push_back(f);
    }
  }
  return out;
}

}  // namespace

// Every grid time from the first IMU sample on gets exactly one output, in order: "no estimate"
// while aligning, then estimates, at the exact multiples of the period whatever the IMU's stamps.
TEST(LocalFilter, OutputsLandOnTheExactGridWhateverTheImuStamps) {
  Host h;
  fi::LocalFilter f(config(), h);
  h.filter = &f;
  for (const auto& s : stream(20, 1))
    f.push(s);
  ASSERT_TRUE(f.ekf().initialized());
  ASSERT_GT(h.out.size(), 150u);
  int64_t expected = 100'000'000;  // gridCeil of the first stamp (0.37 ms +- 1 ms, > 0 here)
  if (h.out.front().t == 0) expected = 0;
  size_t markers = 0;
  for (const auto& o : h.out) {
    EXPECT_EQ(o.t, expected);
    expected += 100'000'000;
    if (!o.estimate) {
      ++markers;
      continue;
    }
    EXPECT_EQ(o.e.t_ns, o.t);
    EXPECT_LT(fn::wgs84::geodeticToNed(o.e.s.pos, kPos).norm(), 3.0);
  }
  EXPECT_NEAR(markers, 50, 2);  // aligned after 5 s of rest
  EXPECT_GT(h.count("gnss_pos_accepted"), 50);
  EXPECT_EQ(h.count("gnss_pos_rejected"), 0);
  EXPECT_TRUE(h.problems.empty());
}

// A fusion-reset master at 1 Hz: the filter stops at each of its grid times until the command
// for it comes. The master's reply here is the local's own estimate with a tighter covariance.
// Commands held back among 0..40 later samples, in random amounts, give the very same estimates as
// commands that come at once: the result is the stream's, not the delivery's.
TEST(LocalFilter, FusionResetCommandsGiveTheSameEstimatesWhateverTheirArrival) {
  auto run = [](unsigned delivery_seed) {
    Host h;
    auto c = config();
    c.master_period_ns = 1'000'000'000;
    fi::LocalFilter f(c, h);
    h.filter = &f;
    std::mt19937 rng(delivery_seed);
    std::uniform_int_distribution<int> hold(0, 40);
    const auto samples = stream(20, 2);
    std::vector<std::pair<int, fi::Command>> due;  // (sample index after which it comes)
    size_t seen = 0;
    for (size_t i = 0; i < samples.size(); ++i) {
      f.push(samples[i]);
      for (; seen < h.out.size(); ++seen) {
        const auto& o = h.out[seen];
        if (o.t % 1'000'000'000 != 0) continue;
        fi::Command cmd;
        cmd.t_ns = o.t;
        cmd.reset = o.estimate;
        if (o.estimate) {
          cmd.fused = o.e;
          cmd.fused.P *= 0.5;
        }
        if (o.estimate) {  // (markers, before the alignment, are not waited at)
          EXPECT_EQ(f.awaiting(), o.t);
          EXPECT_FALSE(f.settled());
        }
        due.emplace_back(static_cast<int>(i) + (delivery_seed == 0 ? 0 : hold(rng)), cmd);
      }
      for (auto d = due.begin(); d != due.end();) {
        if (d->first <= static_cast<int>(i)) {
          f.command(d->second);
          d = due.erase(d);
        } else {
          ++d;
        }
      }
    }
    for (const auto& d : due)
      f.command(d.second);
    EXPECT_GT(h.count("fusion_resets"), 10);
    EXPECT_EQ(h.count("reset_rejected"), 0);
    return h.out;
  };
  const auto at_once = run(0);
  for (unsigned seed : {1u, 2u, 3u}) {
    const auto held = run(seed);
    ASSERT_EQ(held.size(), at_once.size()) << "seed " << seed;
    for (size_t i = 0; i < held.size(); ++i) {
      ASSERT_EQ(held[i].t, at_once[i].t);
      ASSERT_EQ(held[i].estimate, at_once[i].estimate);
      if (!held[i].estimate) continue;
      EXPECT_EQ(held[i].e.s.pos.lat_rad, at_once[i].e.s.pos.lat_rad) << "t " << held[i].t;
      EXPECT_EQ(held[i].e.s.v_n, at_once[i].e.s.v_n);
      EXPECT_EQ(held[i].e.P, at_once[i].e.P);
    }
  }
}

// No command: the filter holds its input until the host's wall-clock bound says the master is
// dead, then goes on without waiting; a command that comes again is announced.
TEST(LocalFilter, ASilentMasterIsPresumedDeadAndItsReturnIsAnnounced) {
  Host h;
  auto c = config();
  c.master_period_ns = 1'000'000'000;
  fi::LocalFilter f(c, h);
  h.filter = &f;
  const auto samples = stream(12, 3);
  size_t i = 0;
  while (i < samples.size() && f.awaiting() == fi::LocalFilter::kNone)
    f.push(samples[i++]);
  ASSERT_NE(f.awaiting(), fi::LocalFilter::kNone);
  const size_t published = h.out.size();
  for (int k = 0; k < 50; ++k)
    f.push(samples[i++]);
  EXPECT_EQ(h.out.size(), published);  // held
  f.presumeMasterDead();
  EXPECT_EQ(f.awaiting(), fi::LocalFilter::kNone);
  EXPECT_TRUE(f.settled());
  for (; i < samples.size(); ++i)
    f.push(samples[i]);
  EXPECT_EQ(f.awaiting(), fi::LocalFilter::kNone);  // no more waits
  EXPECT_GT(h.out.size(), published + 50);
  fi::Command none;
  none.t_ns = h.out.back().t;
  f.command(none);
  ASSERT_FALSE(h.infos.empty());
  EXPECT_NE(h.infos.back().find("commands are back"), std::string::npos);
}

// Fixes that stop: after aiding_timeout of IMU time the receiver is reported silent (once), and
// back when a fix is accepted again.
TEST(LocalFilter, ASilentReceiverIsReportedOnceAndItsReturn) {
  Host h;
  fi::LocalFilter f(config(), h);
  h.filter = &f;
  auto samples = stream(20, 4, 10.0);
  const auto later = stream(30, 4);
  for (const auto& s : later)
    if (s.t_ns > ns(20.0)) samples.push_back(s);
  for (const auto& s : samples)
    f.push(s);
  EXPECT_EQ(h.count("gnss_silent"), 1);
  ASSERT_EQ(h.silent.size(), 2u);
  EXPECT_EQ(h.silent[0], "gnss silent ");
  EXPECT_EQ(h.silent[1], "");
}

// A fix stamped behind the filter's state (not the ordered stream) is counted and not fused.
TEST(LocalFilter, AMeasurementBehindTheStateIsCountedNotFused) {
  Host h;
  fi::LocalFilter f(config(), h);
  h.filter = &f;
  const auto samples = stream(10, 5);
  for (const auto& s : samples)
    f.push(s);
  const int64_t accepted = h.count("gnss_pos_accepted");
  fi::Sample late = samples.back();
  for (const auto& s : samples)
    if (s.kind == fi::Sample::Kind::kGnss) late = s;
  ASSERT_EQ(late.kind, fi::Sample::Kind::kGnss);
  late.t_ns = samples.back().t_ns - 50'000'000;
  f.push(late);
  EXPECT_EQ(h.count("measurement_rejected_late"), 1);
  EXPECT_EQ(h.count("gnss_pos_accepted"), accepted);
}

// The end-of-run verdicts say what was missing.
TEST(LocalFilter, NeverAlignedAndNeverUsedAreProblemsAtTheEnd) {
  {
    Host h;
    fi::LocalFilter f(config(), h);
    f.endOfRun();
    EXPECT_NE(h.problems["not aligned"].find("no IMU sample arrived"), std::string::npos);
  }
  {
    Host h;
    auto c = config();
    c.given_position.reset();  // and no fix: no position to align at
    fi::LocalFilter f(c, h);
    h.filter = &f;
    for (const auto& s : stream(10, 6))
      if (s.kind == fi::Sample::Kind::kImu) f.push(s);
    f.endOfRun();
    EXPECT_NE(h.problems["not aligned"].find("never aligned: "), std::string::npos);
  }
  {
    Host h;
    auto c = config();
    c.use_mag = true;
    fi::LocalFilter f(c, h);
    h.filter = &f;
    for (const auto& s : stream(10, 7))
      f.push(s);
    f.endOfRun();
    EXPECT_EQ(h.problems.count("gnss_pos unused"), 0u);
    EXPECT_NE(h.problems["mag unused"].find("mag aiding never used"), std::string::npos);
  }
}

// Rejoining a running vehicle: the master's fused estimate inside the kept stream starts the
// filter at its instant; the outputs go on from the next grid time with the filter started.
TEST(LocalFilter, ARejoiningFilterStartsFromTheMastersFusedState) {
  Host h;
  auto c = config();
  c.alignment.still_s = 100;  // it cannot align by itself in this run
  c.rejoin = true;
  c.rejoin_window_ns = 5'000'000'000;
  fi::LocalFilter f(c, h);
  h.filter = &f;
  const auto samples = stream(6, 8);
  size_t i = 0;
  for (; samples[i].t_ns < ns(3.0); ++i)
    f.push(samples[i]);
  fn::NavEstimate e;
  e.t_ns = ns(2.5);
  e.s.pos = kPos;
  e.s.q_nb = fn::quaternionFromEuler({30 * kDeg, 1 * kDeg, -2 * kDeg});
  e.P = fn::InsEkf::Cov::Identity() * 1e-2;
  f.fused(e);
  EXPECT_EQ(h.count("rejoined_from_master"), 1);
  ASSERT_TRUE(f.ekf().initialized());
  for (; i < samples.size(); ++i)
    f.push(samples[i]);
  size_t estimates = 0;
  for (const auto& o : h.out)
    if (o.estimate) {
      ++estimates;
      EXPECT_GT(o.t, ns(2.9));  // markers were published up to the newest sample before
      EXPECT_LT(fn::wgs84::geodeticToNed(o.e.s.pos, kPos).norm(), 1.0);
    }
  EXPECT_GT(estimates, 25u);
}

// After the master was presumed dead, its commands for grid times the filter has not reached yet
// (the master, having taken this filter as dead, decided them first) are kept and applied when
// the filter gets there, without a wait. A grid time between them whose command never came is not
// waited at either (the master is past it), and a filter that waits at a grid time while a
// command for a later one arrives stops waiting: the one it waits for is not coming.
TEST(LocalFilter, CommandsAheadOfTheFilterAreAppliedWhenItGetsThere) {
  Host h;
  auto c = config();
  c.master_period_ns = 1'000'000'000;
  fi::LocalFilter f(c, h);
  h.filter = &f;
  const auto samples = stream(14, 9);
  size_t i = 0;
  while (i < samples.size() && f.awaiting() == fi::LocalFilter::kNone)
    f.push(samples[i++]);
  ASSERT_NE(f.awaiting(), fi::LocalFilter::kNone);
  const int64_t first_wait = f.awaiting();
  f.presumeMasterDead();
  auto reset = [&](int64_t t) {
    fi::Command cmd;
    cmd.t_ns = t;
    cmd.reset = true;
    cmd.fused = h.out.back().e;  // a valid estimate (its instant does not matter to the filter)
    cmd.fused.t_ns = t;
    return cmd;
  };
  const int64_t ahead = first_wait + 2'000'000'000, further = first_wait + 3'000'000'000;
  f.command(reset(ahead));  // back from the dead, and ahead of the filter
  f.command(reset(further));
  EXPECT_EQ(h.count("fusion_resets"), 0);
  for (; i < samples.size() && h.out.back().t < further; ++i) {
    f.push(samples[i]);
    EXPECT_EQ(f.awaiting(), fi::LocalFilter::kNone) << "waited although the master is past it";
  }
  EXPECT_EQ(h.count("fusion_resets"), 2);           // at `ahead` and at `further`, each at its time
  EXPECT_EQ(h.count("master_command_missing"), 1);  // first_wait + 1 s: none will come
  EXPECT_EQ(h.count("reset_refused_not_at_its_time"), 0);
  // Waiting at the next grid time; a command for the one after it arrives instead.
  while (i < samples.size() && f.awaiting() == fi::LocalFilter::kNone)
    f.push(samples[i++]);
  ASSERT_EQ(f.awaiting(), further + 1'000'000'000);
  f.command(reset(further + 2'000'000'000));
  EXPECT_EQ(f.awaiting(), fi::LocalFilter::kNone);
  EXPECT_EQ(h.count("master_command_missing"), 2);
  for (; i < samples.size(); ++i)
    f.push(samples[i]);
  EXPECT_EQ(h.count("fusion_resets"), 3);
}
