// core/nav OutputPredictor (nav_now): the fused estimate, delayed and stamped off the IMU's
// grid, carried to every IMU sample. An error-free 200 Hz IMU on a clock off any grid (+3.7 ms,
// 1 ms jitter) on a manoeuvring ground vehicle, against the trajectory's truth at the same
// instants; and against a filter propagated live, covariance included.
#include <gtest/gtest.h>

#include <chrono>

#include "fusion/nav/output_predictor.hpp"
#include "fusion/sim/sensor_sim.hpp"
#include "sim_drive.hpp"

namespace fn = fusion::nav;
namespace fs = fusion::sim;
using fn::Vec3;

namespace {

fs::ImuSimConfig imuConfig() {
  fs::ImuSimConfig c;
  c.rate_hz = 200;
  c.clock.offset_s = 0.0037;
  c.clock.jitter_s = 0.001;
  return c;
}

fn::InsEkf::Cov someCovariance() {
  fn::Vec<fn::InsEkf::N> d;
  d << 0.04, 0.04, 0.09, 0.01, 0.01, 0.01, 1e-6, 1e-6, 4e-6, 1e-8, 1e-8, 1e-8, 1e-4, 1e-4, 1e-4;
  return d.asDiagonal();
}

// The true state at t as a fused estimate (optionally moved north).
fn::NavEstimate truthAt(fs::Trajectory& traj, int64_t t, double north_m = 0) {
  const auto x = traj.at(t);
  fn::NavEstimate e;
  e.t_ns = t;
  e.s = fn::InsState{x.pos, x.v_n, x.q_nb};
  e.s.pos = fn::wgs84::nedToGeodetic(Vec3(north_m, 0, 0), e.s.pos);
  e.P = someCovariance();
  return e;
}

struct Errors {
  double pos = 0, vel = 0, att = 0;
};
Errors errorsOf(const fn::NavEstimate& o, fs::Trajectory& traj) {
  const auto x = traj.at(o.t_ns);
  return {fn::wgs84::geodeticToNed(o.s.pos, x.pos).norm(), (o.s.v_n - x.v_n).norm(),
          fn::rotationVectorFromQuaternion(o.s.q_nb * x.q_nb.conjugate()).norm()};
}

}  // namespace

// Fused estimates on the master's 1 Hz grid (off the IMU's), each arriving 0.35 s of IMU time
// late: every output, at every IMU sample, is the truth there to the integration error.
TEST(OutputPredictor, ADelayedFusedEstimateIsCarriedToEveryImuSampleAsTheTruth) {
  fs::Trajectory traj(fusion::test::testDrive());
  fs::ImuSim imu(fusion::test::testDrive(), imuConfig());
  fn::OutputPredictor p(fn::OutputPredictorConfig{});
  int64_t next_fused = 41'000'000'000;
  Errors worst;
  int outputs = 0, before = 0;
  fs::ImuSample s;
  while (imu.next(s) && s.t_ns < 70'000'000'000) {
    if (s.t_ns < 40'000'000'000) continue;
    if (s.t_ns >= next_fused + 350'000'000) {
      EXPECT_EQ(p.pushFused(truthAt(traj, next_fused)), fn::OutputPredictor::Take::kApplied);
      next_fused += 1'000'000'000;
    }
    const bool out = p.pushImu(s.t_ns, {s.gyro_radps, s.accel_mps2});
    if (!out) {
      ++before;
      continue;
    }
    ++outputs;
    const fn::NavEstimate o = p.output();
    ASSERT_EQ(o.t_ns, s.t_ns);
    const Errors e = errorsOf(o, traj);
    worst.pos = std::max(worst.pos, e.pos);
    worst.vel = std::max(worst.vel, e.vel);
    worst.att = std::max(worst.att, e.att);
  }
  EXPECT_EQ(p.counters().fused_applied, 29u);
  EXPECT_GT(outputs, 5500);
  EXPECT_NEAR(before, 1.35 * 200, 2) << "no output before the first fused one (1.35 s of IMU)";
  std::printf("worst over %d outputs: %.2g m, %.2g m/s, %.2g rad\n", outputs, worst.pos, worst.vel,
              worst.att);
  // At most 1.35 s of integration from a true state with an ideal IMU: millimetres.
  EXPECT_LT(worst.pos, 0.003);
  EXPECT_LT(worst.vel, 0.003);
  EXPECT_LT(worst.att, 1e-5);
}

// The output and its covariance are those of a filter started from the fused estimate at its
// own instant and propagated live through the same samples: the delay changes nothing.
TEST(OutputPredictor, TheOutputIsThatOfAFilterPropagatedLiveFromTheFusedEstimate) {
  fs::Trajectory traj(fusion::test::testDrive());
  fs::ImuSim imu(fusion::test::testDrive(), imuConfig());
  fn::OutputPredictorConfig cfg;
  fn::OutputPredictor p(cfg);
  const int64_t t_f = 55'123'456'789;  // between two IMU samples
  fn::NavEstimate e = truthAt(traj, t_f);
  e.bg = Vec3(1e-4, -2e-4, 3e-4);
  e.ba = Vec3(0.01, -0.02, 0.005);
  fn::InsEkf live(cfg.ekf);
  ASSERT_EQ(live.reset(e.s, e.bg, e.ba, e.P), fn::Status::kOk);
  fn::InsTimeline tl;
  fs::ImuSample s, prev;
  bool have_prev = false, live_started = false;
  int compared = 0;
  while (imu.next(s) && s.t_ns < 57'000'000'000) {
    if (s.t_ns < 54'000'000'000) continue;
    const fn::InertialSample in{s.gyro_radps, s.accel_mps2};
    if (!live_started && have_prev && s.t_ns > t_f) {
      tl.start(prev.t_ns, {prev.gyro_radps, prev.accel_mps2});
      tl.pushImu(s.t_ns, in);
      // The live filter starts at t_f: the state before it is the fused estimate itself.
      fn::InsEkf discard(cfg.ekf);
      discard.reset(e.s, e.bg, e.ba, e.P);
      ASSERT_EQ(tl.propagate(discard, t_f), fn::Status::kOk);
      ASSERT_EQ(tl.propagate(live, s.t_ns), fn::Status::kOk);
      live_started = true;
    } else if (live_started) {
      ASSERT_TRUE(tl.pushImu(s.t_ns, in));
      ASSERT_EQ(tl.propagate(live, s.t_ns), fn::Status::kOk);
    }
    p.pushImu(s.t_ns, in);
    if (s.t_ns > t_f + 500'000'000 && p.counters().fused_applied == 0) {
      ASSERT_EQ(p.pushFused(e), fn::OutputPredictor::Take::kApplied);  // 0.5 s late
    }
    if (p.counters().fused_applied == 1) {
      const fn::NavEstimate o = p.output();
      EXPECT_LT(fn::wgs84::geodeticToNed(o.s.pos, live.state().pos).norm(), 1e-9);
      EXPECT_LT((o.s.v_n - live.state().v_n).norm(), 1e-12);
      EXPECT_LT((o.P - live.covariance()).norm(), 1e-12 * live.covariance().norm());
      EXPECT_EQ(o.bg, live.gyroBias());
      ++compared;
    }
    prev = s;
    have_prev = true;
  }
  EXPECT_GT(compared, 250);
}

// A correction of 1 m: without smoothing the output steps by it; with smoothing_tau_s it starts
// where it was and converges as exp(-t/tau), and the covariance covers the offset meanwhile.
TEST(OutputPredictor, ACorrectionIsStepOrBlendAndTheCovarianceCoversTheOffset) {
  for (const double tau : {0.0, 0.2}) {
    fs::Trajectory traj(fusion::test::testDrive());
    fs::ImuSim imu(fusion::test::testDrive(), imuConfig());
    fn::OutputPredictorConfig cfg;
    cfg.smoothing_tau_s = tau;
    fn::OutputPredictor p(cfg);
    fs::ImuSample s;
    double before = NAN, at = NAN, after_1s = NAN, var_at = NAN;
    int64_t t_corr = 0;
    while (imu.next(s) && s.t_ns < 54'000'000'000) {
      if (s.t_ns < 50'000'000'000) continue;
      if (s.t_ns > 50'500'000'000 && p.counters().fused_applied == 0)
        p.pushFused(truthAt(traj, 50'100'000'000));
      if (s.t_ns > 52'300'000'000 && p.counters().fused_applied == 1) {
        before = errorsOf(p.output(), traj).pos;
        p.pushFused(truthAt(traj, 52'000'000'000, 1.0));  // 1 m north
        at = errorsOf(p.output(), traj).pos;
        var_at = p.output().P(0, 0);
        t_corr = s.t_ns;
      }
      p.pushImu(s.t_ns, {s.gyro_radps, s.accel_mps2});
      if (t_corr && s.t_ns >= t_corr + 1'000'000'000 && std::isnan(after_1s))
        after_1s = errorsOf(p.output(), traj).pos;
    }
    EXPECT_NEAR(p.lastCorrectionM(), 1.0, 0.01) << tau;
    EXPECT_LT(before, 0.003) << tau;
    if (tau == 0) {
      EXPECT_NEAR(at, 1.0, 0.01);
      EXPECT_NEAR(after_1s, 1.0, 0.01);  // it is the fused estimate's error, carried
      EXPECT_NEAR(var_at, 0.04, 0.01);
    } else {
      EXPECT_LT(at, 0.01) << "no jump";
      EXPECT_NEAR(after_1s, 1.0 - std::exp(-1.0 / tau), 0.02);
      EXPECT_GT(var_at, 0.04 + 0.98);  // P + offset^2
    }
  }
}

TEST(OutputPredictor, EarlyOldBackwardsAndInvalidEstimatesAreCountedNotUsed) {
  fs::Trajectory traj(fusion::test::testDrive());
  fs::ImuSim imu(fusion::test::testDrive(), imuConfig());
  fn::OutputPredictorConfig cfg;
  cfg.buffer_s = 1.0;
  fn::OutputPredictor p(cfg);
  using T = fn::OutputPredictor::Take;
  fs::ImuSample s;
  while (imu.next(s) && s.t_ns < 53'000'000'000)
    if (s.t_ns >= 50'000'000'000) p.pushImu(s.t_ns, {s.gyro_radps, s.accel_mps2});
  EXPECT_FALSE(p.hasOutput());
  EXPECT_EQ(p.pushFused(truthAt(traj, 51'000'000'000)), T::kTooOld);  // 2 s back, 1 s kept
  fn::NavEstimate bad = truthAt(traj, 52'500'000'000);
  bad.P(0, 0) = -1;
  EXPECT_EQ(p.pushFused(bad), T::kInvalid);
  EXPECT_EQ(p.pushFused(truthAt(traj, 53'100'000'000)), T::kPending);  // ahead of the IMU
  EXPECT_FALSE(p.hasOutput());
  // The IMU reaches it: applied then, and the output starts.
  bool out = false;
  while (!out && imu.next(s))
    out = p.pushImu(s.t_ns, {s.gyro_radps, s.accel_mps2});
  EXPECT_GE(s.t_ns, 53'100'000'000);
  EXPECT_LT(s.t_ns, 53'100'000'000 + 7'000'000);
  EXPECT_EQ(p.counters().fused_applied, 1u);
  EXPECT_LT(errorsOf(p.output(), traj).pos, 0.001);
  EXPECT_EQ(p.pushFused(truthAt(traj, 53'000'000'000)), T::kBackwards);
  EXPECT_FALSE(p.pushImu(s.t_ns, {s.gyro_radps, s.accel_mps2}));  // not after the newest
  EXPECT_EQ(p.counters().imu_out_of_order, 1u);
  EXPECT_EQ(p.counters().fused_too_old, 1u);
  EXPECT_EQ(p.counters().fused_invalid, 1u);
  EXPECT_EQ(p.counters().fused_backwards, 1u);
}

// One IMU sample stamped 10^6 s ahead: not propagated across (that would be 10^8 steps of the
// strapdown); the output stops there, counted, and starts again from the next fused estimate
// after it. A gap within max_span_s is crossed as before.
TEST(OutputPredictor, AnImuSpanBeyondMaxSpanIsNotCrossedAndTheOutputRestartsAfterIt) {
  fs::Trajectory traj(fusion::test::testDrive());
  fs::ImuSim imu(fusion::test::testDrive(), imuConfig());
  fn::OutputPredictorConfig c;
  c.max_span_s = 1.0;
  fn::OutputPredictor p(c);
  fs::ImuSample s;
  auto in = [&] { return fn::InertialSample{s.gyro_radps, s.accel_mps2}; };
  while (imu.next(s) && s.t_ns < 41'000'000'000) {
  }
  p.pushImu(s.t_ns, in());
  EXPECT_EQ(p.pushFused(truthAt(traj, s.t_ns)), fn::OutputPredictor::Take::kApplied);
  for (int i = 0; i < 100; ++i) {
    imu.next(s);
    EXPECT_TRUE(p.pushImu(s.t_ns, in()));
  }
  imu.next(s);
  const auto far = s;
  const auto t0 = std::chrono::steady_clock::now();
  EXPECT_FALSE(p.pushImu(far.t_ns + 1'000'000'000'000'000, in()));
  EXPECT_LT(std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count(), 0.1);
  EXPECT_EQ(p.counters().imu_spans_refused, 1u);
  EXPECT_FALSE(p.hasOutput());
  // A new fused estimate after the jump starts it again.
  const int64_t t = far.t_ns + 1'000'000'000'000'000;
  EXPECT_FALSE(p.pushImu(t + 5'000'000, in()));
  fn::NavEstimate e = truthAt(traj, far.t_ns);
  e.t_ns = t;
  EXPECT_EQ(p.pushFused(e), fn::OutputPredictor::Take::kApplied);
  EXPECT_TRUE(p.pushImu(t + 10'000'000, in()));
}
