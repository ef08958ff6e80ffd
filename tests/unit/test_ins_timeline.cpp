// core/nav InsTimeline: the INS state at any instant between IMU samples (the time contract's
// first rule). An error-free IMU on a manoeuvring ground vehicle, sampled on a clock off any grid
// (100 Hz + 3.7 ms, 1 ms jitter), against the trajectory's truth at the same instants.
#include <gtest/gtest.h>

#include <random>

#include "fusion/nav/federated.hpp"
#include "fusion/nav/ins_timeline.hpp"
#include "fusion/sim/sensor_sim.hpp"
#include "sim_drive.hpp"

namespace fn = fusion::nav;
namespace fs = fusion::sim;
using fn::Vec3;

namespace {

struct Drive {
  fs::Trajectory traj{fusion::test::testDrive()};
  fs::ImuSim imu;
  fn::InsEkf ekf{fn::InsEkfConfig{}};
  fn::InsTimeline tl;
  explicit Drive(double jitter_s) : imu(fusion::test::testDrive(), config(jitter_s)) {
    fs::ImuSample s;
    fs::TruthState t;
    do {  // start 20 s in, at a sample, on the true state
      imu.next(s, &t);
    } while (s.t_ns < 20'000'000'000);
    ekf.initialize(fn::InsState{t.pos, t.v_n, t.q_nb}, Vec3::Zero(), Vec3::Zero());
    tl.start(s.t_ns, {s.gyro_radps, s.accel_mps2});
  }
  static fs::ImuSimConfig config(double jitter_s) {
    fs::ImuSimConfig c;
    c.rate_hz = 100;
    c.clock.offset_s = 0.0037;
    c.clock.jitter_s = jitter_s;
    return c;
  }
  bool next() {
    fs::ImuSample s;
    if (!imu.next(s)) return false;
    return tl.pushImu(s.t_ns, {s.gyro_radps, s.accel_mps2});
  }
  double positionError(int64_t t) {
    return fn::wgs84::geodeticToNed(traj.at(t).pos, ekf.state().pos).norm();
  }
};

}  // namespace

TEST(InsTimeline, TheStateAtAnInstantBetweenSamplesIsTheTruthThere) {
  Drive r(0.001);
  std::mt19937_64 rng(3);
  double worst = 0, worst_prev_sample = 0;
  for (int k = 0; k < 300 && r.next(); ++k) {
    // An instant inside the interval (previous sample, newest sample].
    const int64_t a = r.tl.stateTime(), b = r.tl.imuTime();
    const int64_t tm = a + 1 +
                       static_cast<int64_t>(std::uniform_real_distribution<double>(
                           0, static_cast<double>(b - a - 1))(rng));
    // What applying a measurement at the previous sample's state would be off by.
    worst_prev_sample = std::max(worst_prev_sample, r.positionError(tm));
    ASSERT_EQ(r.tl.propagate(r.ekf, tm), fn::Status::kOk);
    EXPECT_EQ(r.tl.stateTime(), tm);
    worst = std::max(worst, r.positionError(tm));
    ASSERT_EQ(r.tl.propagate(r.ekf, b), fn::Status::kOk);
  }
  // 3 s of integration with an ideal IMU: millimetres; a whole IMU interval at 15 m/s: cm.
  EXPECT_LT(worst, 0.003);
  EXPECT_GT(worst_prev_sample, 0.03);
}

TEST(InsTimeline, SplittingAnIntervalChangesTheEstimateOnlyByTheIntegrationError) {
  Drive whole(0.0), split(0.0);
  for (int k = 0; k < 200; ++k) {
    ASSERT_TRUE(whole.next());
    ASSERT_TRUE(split.next());
    ASSERT_EQ(whole.tl.propagate(whole.ekf, whole.tl.imuTime()), fn::Status::kOk);
    const int64_t a = split.tl.stateTime(), b = split.tl.imuTime();
    for (int64_t t : {a + (b - a) / 3, a + (b - a) / 2, b})
      ASSERT_EQ(split.tl.propagate(split.ekf, t), fn::Status::kOk);
  }
  const auto d = fn::errorDifference(fn::estimateOf(split.ekf, 0), fn::estimateOf(whole.ekf, 0));
  EXPECT_LT(d.head<3>().norm(), 1e-4);      // m, after 2 s
  EXPECT_LT(d.segment<3>(6).norm(), 1e-7);  // rad
  const double p_rel =
      (split.ekf.covariance() - whole.ekf.covariance()).norm() / whole.ekf.covariance().norm();
  EXPECT_LT(p_rel, 1e-3);
}

TEST(InsTimeline, RefusesTimesOutsideTheIntervalAndSamplesBeforeTheStateReachedTheEnd) {
  Drive r(0.0);
  ASSERT_TRUE(r.next());
  const int64_t a = r.tl.stateTime(), b = r.tl.imuTime();
  EXPECT_EQ(r.tl.propagate(r.ekf, b + 1), fn::Status::kOutOfOrder);
  EXPECT_EQ(r.tl.propagate(r.ekf, a - 1), fn::Status::kOutOfOrder);
  EXPECT_FALSE(r.tl.pushImu(b + 10'000'000, {}));  // the state is still at a
  ASSERT_EQ(r.tl.propagate(r.ekf, (a + b) / 2), fn::Status::kOk);
  EXPECT_EQ(r.tl.propagate(r.ekf, a), fn::Status::kOutOfOrder);  // backwards
  ASSERT_EQ(r.tl.propagate(r.ekf, b), fn::Status::kOk);
  EXPECT_FALSE(r.tl.pushImu(b, {}));  // not after the newest
  EXPECT_TRUE(r.tl.pushImu(b + 10'000'000, {}));
}

TEST(InsTimeline, AGapHeldWithThePreviousSampleIsIntegratedInShortSteps) {
  Drive r(0.0);
  ASSERT_TRUE(r.next());
  ASSERT_EQ(r.tl.propagate(r.ekf, r.tl.imuTime()), fn::Status::kOk);
  const fn::InertialSample held = r.tl.sampleAt(r.tl.imuTime());
  const int64_t t0 = r.tl.imuTime();
  ASSERT_TRUE(r.tl.pushImu(t0 + 500'000'000, {Vec3(1, 2, 3), Vec3(4, 5, 6)}, true));
  const fn::InertialSample mid = r.tl.sampleAt(t0 + 250'000'000);
  EXPECT_EQ(mid.w_ib_b, held.w_ib_b);
  EXPECT_EQ(mid.f_b, held.f_b);
  ASSERT_EQ(r.tl.propagate(r.ekf, t0 + 500'000'000), fn::Status::kOk);
  // The next interval begins with the real sample at the end of the gap.
  ASSERT_TRUE(r.tl.pushImu(t0 + 510'000'000, {Vec3(1, 2, 3), Vec3(4, 5, 6)}));
  EXPECT_EQ(r.tl.sampleAt(t0 + 505'000'000).f_b, Vec3(4, 5, 6));
}

// A state from elsewhere at an instant between two samples (a local rejoining from the master's
// fused state): started there, the timeline goes on exactly as one that reached the instant itself.
TEST(InsTimeline, StartedBetweenSamplesGoesOnAsOneThatReachedTheInstant) {
  Drive r(0.001);
  for (int k = 0; k < 37; ++k) {
    ASSERT_TRUE(r.next());
    ASSERT_EQ(r.tl.propagate(r.ekf, r.tl.imuTime()), fn::Status::kOk);
  }
  const int64_t t_a = r.tl.stateTime();
  const fn::InertialSample s_a = r.tl.sampleAt(t_a);
  ASSERT_TRUE(r.next());
  const int64_t t_b = r.tl.imuTime();
  const fn::InertialSample s_b = r.tl.sampleAt(t_b);
  const int64_t t_f = t_a + (t_b - t_a) * 2 / 5;
  ASSERT_EQ(r.tl.propagate(r.ekf, t_f), fn::Status::kOk);
  fn::InsEkf rejoined = r.ekf;  // the "fused" state at t_f
  fn::InsTimeline tl;
  EXPECT_FALSE(tl.startBetween(t_a, s_a, t_b, s_b, t_b + 1));
  EXPECT_FALSE(tl.startBetween(t_b, s_b, t_b, s_b, t_b));
  EXPECT_FALSE(tl.started());
  ASSERT_TRUE(tl.startBetween(t_a, s_a, t_b, s_b, t_f));
  EXPECT_EQ(tl.stateTime(), t_f);
  EXPECT_EQ(tl.imuTime(), t_b);
  EXPECT_FALSE(tl.pushImu(t_b + 10'000'000, s_b));  // the state has not reached t_b yet
  ASSERT_EQ(tl.propagate(rejoined, t_b), fn::Status::kOk);
  ASSERT_EQ(r.tl.propagate(r.ekf, t_b), fn::Status::kOk);
  for (int k = 0; k < 50; ++k) {
    fs::ImuSample s;
    ASSERT_TRUE(r.imu.next(s));
    ASSERT_TRUE(r.tl.pushImu(s.t_ns, {s.gyro_radps, s.accel_mps2}));
    ASSERT_TRUE(tl.pushImu(s.t_ns, {s.gyro_radps, s.accel_mps2}));
    ASSERT_EQ(r.tl.propagate(r.ekf, s.t_ns), fn::Status::kOk);
    ASSERT_EQ(tl.propagate(rejoined, s.t_ns), fn::Status::kOk);
  }
  const auto d = fn::errorDifference(fn::estimateOf(rejoined, 0), fn::estimateOf(r.ekf, 0));
  EXPECT_LT(d.norm(), 1e-15);  // the same steps (errorDifference itself rounds: ~1e-35)
  EXPECT_EQ((rejoined.covariance() - r.ekf.covariance()).norm(), 0.0);
}
