// The error-state INS EKF on simulated data: consistency (NEES over Monte-Carlo seeds), accuracy,
// the chi-square gate against a GNSS jump, the reset rule, and information sharing (1/beta).
#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <sstream>

#include "fusion/estimation/consistency.hpp"
#include "fusion/nav/compass.hpp"
#include "fusion/nav/ins_ekf.hpp"
#include "fusion/nav/ins_smoother.hpp"
#include "fusion/runlog/smoother.hpp"
#include "fusion/sim/sensor_sim.hpp"
#include "sim_drive.hpp"

namespace fn = fusion::nav;
namespace fs = fusion::sim;
using fn::Vec3;

namespace {

fs::TrajectoryConfig drive() {
  return fusion::test::testDrive();
}

struct Options {
  uint64_t seed = 1;
  double beta = 1.0;
  bool jump = false;
  double jump_duration_s = 0.5;
};

struct Result {
  double rmse_pos = 0, mean_nees = 0;
  std::vector<double> nees;  // per GNSS epoch after the first 10 s
  int rejected = 0, resets = 0;
  double max_pos_error_during_jump = 0;
};

Result run(const Options& o) {
  fs::ImuSimConfig ic;
  ic.rate_hz = 100;
  ic.seed = o.seed;
  ic.gyro.noise.white_density = 0.005 * fn::kDegToRad;
  ic.gyro.errors.bias = Vec3(0.02, -0.01, 0.015) * fn::kDegToRad;
  ic.accel.noise.white_density = 0.0006;
  ic.accel.errors.bias = Vec3(0.02, -0.015, 0.03);
  fs::GnssSimConfig gc;
  gc.rate_hz = 10;
  gc.seed = o.seed;
  gc.pos_std_m = Vec3(1.0, 1.0, 2.0);
  gc.vel_std_mps = Vec3(0.05, 0.05, 0.1);
  gc.lever_arm_b_m = Vec3(0.5, 0.0, -1.2);
  if (o.jump) gc.jumps = {{80.0, o.jump_duration_s, Vec3(20, 0, 0)}};
  fs::ImuSim imu(drive(), ic);
  fs::GnssSim gnss(drive(), gc);

  fn::InsEkfConfig fc;
  fc.noise.gyro_noise_density = 0.005 * fn::kDegToRad;
  fc.noise.accel_noise_density = 0.0006;
  fc.noise.gyro_bias_random_walk = 1e-7;
  fc.noise.accel_bias_random_walk = 1e-6;
  fc.initial = {1.0, 0.1, 0.005, 0.02, 5e-4, 0.05};
  fc.lever_arm_b = gc.lever_arm_b_m;
  fc.beta = o.beta;
  fn::InsEkf f(fc);

  fs::ImuSample s;
  fs::TruthState truth;
  imu.next(s, &truth);
  // Initial errors drawn from the filter's initial covariance (beta = 1 part).
  std::mt19937_64 rng(o.seed * 7919 + 1);
  std::normal_distribution<double> nd;
  fn::InsState x0{truth.pos, truth.v_n, truth.q_nb};
  const Vec3 dp(nd(rng) * 1.0, nd(rng) * 1.0, nd(rng) * 1.0);
  x0.pos = fn::wgs84::nedToGeodetic(dp, truth.pos);
  x0.v_n += Vec3(nd(rng), nd(rng), nd(rng)) * 0.1;
  x0.q_nb =
      fn::quaternionFromRotationVector(Vec3(nd(rng) * 0.005, nd(rng) * 0.005, nd(rng) * 0.02)) *
      truth.q_nb;
  f.initialize(x0, Vec3::Zero(), Vec3::Zero());

  fs::GnssSample g;
  bool have_g = gnss.next(g);
  fn::InertialSample prev{s.gyro_radps, s.accel_mps2};
  int64_t prev_t = s.t_ns;
  Result r;
  double se = 0;
  int n = 0;
  while (imu.next(s, &truth)) {
    const fn::InertialSample cur{s.gyro_radps, s.accel_mps2};
    EXPECT_EQ(f.predict(prev, cur, (s.t_ns - prev_t) * 1e-9), fusion::estimation::Status::kOk);
    prev = cur;
    prev_t = s.t_ns;
    while (have_g && g.t_ns <= s.t_ns) {
      fn::Mat3 Rp = g.pos_std_m.array().square().matrix().asDiagonal();
      fn::Mat3 Rv = g.vel_std_mps.array().square().matrix().asDiagonal();
      const auto a = f.updatePosition(g.pos, Rp);
      f.updateVelocity(g.v_n, Rv);
      r.rejected += !a.accepted;
      r.resets += a.reset;
      if (std::getenv("NEES_DEBUG") && (a.reset || !a.accepted))
        std::printf("t=%.1f %s nis %.1f\n", g.t_ns * 1e-9, a.reset ? "reset" : "rejected", a.nis);
      const Vec3 e = fn::wgs84::geodeticToNed(truth.pos, f.state().pos);
      if (o.jump && g.t_ns >= 80e9 && g.t_ns < 95e9)
        r.max_pos_error_during_jump = std::max(r.max_pos_error_during_jump, e.norm());
      if (g.t_ns > 10e9) {
        fusion::estimation::Vec<9> err;
        // (segment assignment: the comma initializer trips GCC 12's -Warray-bounds with AVX-512)
        err.segment<3>(0) = e;
        err.segment<3>(3) = truth.v_n - f.state().v_n;
        err.segment<3>(6) =
            fn::rotationVectorFromQuaternion(truth.q_nb * f.state().q_nb.conjugate());
        const fusion::estimation::Mat<9, 9> P = f.covariance().topLeftCorner<9, 9>();
        r.nees.push_back(err.dot(P.ldlt().solve(err)));
        if (std::getenv("NEES_DEBUG") && n % 100 == 0) {
          const fn::Mat3 Pp = P.block<3, 3>(0, 0), Pv = P.block<3, 3>(3, 3),
                         Pa = P.block<3, 3>(6, 6);
          const Vec3 ep = err.segment<3>(0), ev = err.segment<3>(3), ea = err.segment<3>(6);
          std::printf(
              "t=%.1f pos %.2f vel %.2f att %.2f | att err %.2e %.2e %.2e sd %.2e %.2e %.2e\n",
              g.t_ns * 1e-9, ep.dot(Pp.ldlt().solve(ep)), ev.dot(Pv.ldlt().solve(ev)),
              ea.dot(Pa.ldlt().solve(ea)), ea.x(), ea.y(), ea.z(), std::sqrt(Pa(0, 0)),
              std::sqrt(Pa(1, 1)), std::sqrt(Pa(2, 2)));
        }
        se += e.squaredNorm();
        ++n;
      }
      have_g = gnss.next(g);
    }
  }
  r.rmse_pos = std::sqrt(se / n);
  for (double v : r.nees)
    r.mean_nees += v / static_cast<double>(r.nees.size());
  return r;
}

}  // namespace

// Monte-Carlo consistency: 20 seeds, NEES of position, velocity and attitude (9 dof) averaged
// over the seeds at every GNSS epoch must lie inside the two-sided 95 % chi-square bounds of a
// 20-run average in at least 85 % of the epochs (measured 2026-12-14: 89.7 %; the misses
// cluster at the starts of turns), and the grand mean inside them too (measured 8.3).
TEST(InsEkf, GnssAidedFilterIsConsistentOverTwentySeeds) {
  const int runs = 20;
  std::vector<double> avg;
  double rmse = 0;
  int rejected = 0;
  for (int k = 0; k < runs; ++k) {
    Options o;
    o.seed = 100 + static_cast<uint64_t>(k);
    const Result r = run(o);
    if (avg.empty()) avg.assign(r.nees.size(), 0.0);
    for (std::size_t i = 0; i < avg.size() && i < r.nees.size(); ++i)
      avg[i] += r.nees[i] / runs;
    rmse += r.rmse_pos / runs;
    rejected += r.rejected;
  }
  const auto b = fusion::estimation::averageChiSquareBounds(9, runs, 0.95);
  int inside = 0;
  double grand = 0;
  for (double v : avg) {
    inside += v >= b.lower && v <= b.upper;
    grand += v / static_cast<double>(avg.size());
  }
  const double fraction = static_cast<double>(inside) / static_cast<double>(avg.size());
  std::printf(
      "INS/GNSS 20 seeds: mean NEES %.2f (95 %% bounds of a 20-run mean %.2f..%.2f), "
      "%.1f %% of epochs inside, mean position RMSE %.3f m\n",
      grand, b.lower, b.upper, 100 * fraction, rmse);
  // 20 x 1400 GNSS position epochs at a 0.9999 gate: about 3 false rejections expected.
  EXPECT_LE(rejected, 12);
  EXPECT_GE(fraction, 0.85);
  EXPECT_GE(grand, b.lower);
  EXPECT_LE(grand, b.upper);
  EXPECT_LT(rmse, 1.0);
}

TEST(InsEkf, A20mGnssJumpIsRejectedOnItsFirstSampleAndMovesTheFilterBelow1m) {
  Options o;
  o.jump = true;  // 0.5 s of +20 m north: 5 epochs, all rejected
  const Result r = run(o);
  std::printf("20 m jump: %d epochs rejected, worst position error during it %.3f m\n", r.rejected,
              r.max_pos_error_during_jump);
  EXPECT_EQ(r.rejected, 5);
  EXPECT_EQ(r.resets, 0);
  EXPECT_LT(r.max_pos_error_during_jump, 1.0);
}

TEST(InsEkf, APersistentOffsetTriggersTheResetRuleAfterTenRejections) {
  Options o;
  o.jump = true;
  o.jump_duration_s = 30;  // the receiver's position stays 20 m off for 30 s, then comes back
  const Result r = run(o);
  EXPECT_EQ(r.resets, 2);     // once onto the offset, once back
  EXPECT_EQ(r.rejected, 20);  // ten each time
}

TEST(InsEkf, InformationSharingScalesInitialAndProcessCovarianceByOneOverBeta) {
  fn::InsEkfConfig c;
  fn::InsEkf full(c);
  c.beta = 0.25;
  fn::InsEkf quarter(c);
  fn::InsState s{fn::wgs84::fromDegrees(10, 10, 0), Vec3::Zero(), fn::Quat::Identity()};
  full.initialize(s, Vec3::Zero(), Vec3::Zero());
  quarter.initialize(s, Vec3::Zero(), Vec3::Zero());
  EXPECT_TRUE(quarter.covariance().isApprox(full.covariance() * 4.0));
  const fn::InertialSample at_rest{Vec3::Zero(), Vec3(0, 0, -9.78)};
  for (int k = 0; k < 100; ++k) {
    full.predict(at_rest, at_rest, 0.01);
    quarter.predict(at_rest, at_rest, 0.01);
  }
  EXPECT_TRUE(quarter.covariance().isApprox(full.covariance() * 4.0, 1e-9));
}

TEST(InsEkf, RefusesBadInputWithoutTouchingTheState) {
  fn::InsEkf f(fn::InsEkfConfig{});
  fn::InsState s{fn::wgs84::fromDegrees(10, 10, 0), Vec3::Zero(), fn::Quat::Identity()};
  const fn::InertialSample ok{Vec3::Zero(), Vec3(0, 0, -9.78)};
  EXPECT_EQ(f.predict(ok, ok, 0.01), fusion::estimation::Status::kNotInitialized);
  f.initialize(s, Vec3::Zero(), Vec3::Zero());
  const auto P = f.covariance();
  const fn::InertialSample bad{Vec3(NAN, 0, 0), Vec3(0, 0, -9.78)};
  EXPECT_EQ(f.predict(ok, bad, 0.01), fusion::estimation::Status::kNonFinite);
  EXPECT_EQ(f.predict(ok, ok, -0.01), fusion::estimation::Status::kOutOfOrder);
  EXPECT_TRUE(f.covariance() == P);
  const auto r = f.updatePosition(s.pos, fn::Mat3::Identity() * -1.0);
  EXPECT_FALSE(r.accepted);
  EXPECT_TRUE(f.covariance() == P);
  EXPECT_THROW(fn::InsEkf(fn::InsEkfConfig{{}, {}, 1.5}), fusion::estimation::ConfigError);
}

// The magnetometer heading is levelled with the filter's own tilt, so its error carries the tilt
// error: the innovation variance the filter uses (y^2 / NIS) equals H P H' + R with H
// differentiated numerically through the compass function itself (nav::headingFromTilt) — the
// tilt's share enters as noise (a diagonal P here, so both forms agree to the yaw Jacobian's
// tan(pitch) terms).
TEST(InsEkf, MagneticHeadingVarianceCarriesTheTiltErrorThroughTheVerticalField) {
  const Vec3 m_n = fusion::sim::magneticFieldNed(48.0, 63.5 * fn::kDegToRad, 2.8 * fn::kDegToRad);
  const fn::Quat q_hat =
      fn::quaternionFromEuler({5 * fn::kDegToRad, -3 * fn::kDegToRad, 40 * fn::kDegToRad});
  const fn::EulerZYX e_hat = fn::eulerFromQuaternion(q_hat);
  auto measuredMinusYaw = [&](const Vec3& psi) {
    const fn::Mat3 C = (fn::Mat3::Identity() + fn::skew(psi)) * q_hat.toRotationMatrix();
    fn::CompassSolution cs;
    EXPECT_EQ(fn::headingFromTilt({e_hat.roll, e_hat.pitch}, C.transpose() * m_n,
                                  2.8 * fn::kDegToRad, cs),
              fusion::estimation::Status::kOk);
    return fn::wrapAngle(cs.heading_rad - e_hat.yaw);
  };
  Vec3 H;
  const double d = 1e-6;
  for (int i = 0; i < 3; ++i) {
    Vec3 dp = Vec3::Zero();
    dp(i) = d;
    H(i) = (measuredMinusYaw(dp) - measuredMinusYaw(-dp)) / (2 * d);
  }
  EXPECT_NEAR(H(2), 1.0, 1e-6);
  EXPECT_GT(std::abs(H(0)) + std::abs(H(1)), 1.5) << "tan(63.5 deg) ~ 2: the tilt matters";

  fn::InsEkf f(fn::InsEkfConfig{});
  fn::InsState s{fn::wgs84::fromDegrees(47, 8, 400), Vec3::Zero(), q_hat};
  f.initialize(s, Vec3::Zero(), Vec3::Zero());
  fn::InsEkf::Cov P = fn::InsEkf::Cov::Identity() * 1e-6;
  const Vec3 var_psi(1e-4, 2e-4, 3e-4);
  for (int i = 0; i < 3; ++i)
    P(6 + i, 6 + i) = var_psi(i);
  ASSERT_EQ(f.reset(s, Vec3::Zero(), Vec3::Zero(), P), fusion::estimation::Status::kOk);
  const double R = 1e-4;
  const double y = measuredMinusYaw(Vec3(0.004, -0.003, 0.002));
  const auto r = f.updateMagneticHeading(e_hat.yaw + y, R, m_n);
  ASSERT_EQ(r.status, fusion::estimation::Status::kOk);
  const double S_expected = H.cwiseProduct(H).dot(var_psi) + R;
  EXPECT_NEAR(y * y / r.nis, S_expected, 1e-3 * S_expected);
}

// Re-acquisition after an outage: a fix far outside the dead-reckoned covariance is rejected by
// the gate, unless the filter was armed for a re-acquisition: then the whole covariance is scaled
// by NIS / dof (correlations kept) and the fix taken; one position update disarms it.
TEST(InsEkf, AReacquisitionScalesTheCovarianceInsteadOfRejectingTheReturningFix) {
  fn::InsEkfConfig c;
  c.initial.position_m = 0.1;
  fn::InsEkf armed(c);
  fn::InsState s{fn::wgs84::fromDegrees(47, 8, 400), Vec3(10, 0, 0), fn::Quat::Identity()};
  armed.initialize(s, Vec3::Zero(), Vec3::Zero());
  const fn::InertialSample level{Vec3::Zero(), Vec3(0, 0, -9.807)};
  for (int k = 0; k < 100; ++k)
    ASSERT_EQ(armed.predict(level, level, 0.01), fusion::estimation::Status::kOk);
  fn::InsEkf plain = armed;
  const fn::InsEkf::Cov P0 = armed.covariance();
  const fn::wgs84::Geodetic off = fn::wgs84::nedToGeodetic(Vec3(8, -3, 0), armed.state().pos);
  const fn::Mat3 R = fn::Mat3::Identity() * 1e-4;
  const auto rp = plain.updatePosition(off, R);
  EXPECT_FALSE(rp.accepted);
  EXPECT_EQ(rp.status, fusion::estimation::Status::kRejectedByGate);
  armed.armReacquisition();
  const auto ra = armed.updatePosition(off, R);
  ASSERT_TRUE(ra.accepted);
  EXPECT_NEAR(ra.faded, rp.nis / 3, 1e-6 * ra.faded);
  EXPECT_EQ(armed.fadings(), 1);
  EXPECT_LT(fn::wgs84::geodeticToNed(armed.state().pos, off).norm(), 0.05) << "on the fix";
  // Disarmed: the next fix as far off is gated again.
  const fn::wgs84::Geodetic again = fn::wgs84::nedToGeodetic(Vec3(-30, 0, 0), armed.state().pos);
  EXPECT_FALSE(armed.updatePosition(again, R).accepted);
  EXPECT_EQ(armed.fadings(), 1);
  EXPECT_GT(P0(0, 0), 0);
}

// An IMU gap: the covariance grows by the unmeasured motion the stated bounds allow.
TEST(InsEkf, BridgingAnImuGapOpensTheCovarianceForTheUnmeasuredMotion) {
  fn::InsEkf f(fn::InsEkfConfig{});
  fn::InsState s{fn::wgs84::fromDegrees(47, 8, 400), Vec3(10, 0, 0), fn::Quat::Identity()};
  f.initialize(s, Vec3::Zero(), Vec3::Zero());
  fn::InsEkf g = f;
  const fn::InertialSample held{Vec3::Zero(), Vec3(0, 0, -9.807)};
  ASSERT_EQ(f.bridgeGap(held, 0.5, 2.0, 0.1), fusion::estimation::Status::kOk);
  for (int k = 0; k < 50; ++k)
    ASSERT_EQ(g.predict(held, held, 0.01), fusion::estimation::Status::kOk);
  const auto d = f.covariance() - g.covariance();
  EXPECT_NEAR(d(3, 3), 4.0 * 0.25, 1e-9);        // (a T)^2
  EXPECT_NEAR(d(0, 0), 4.0 * 0.0625 / 4, 1e-9);  // (a T^2 / 2)^2
  EXPECT_NEAR(d(0, 3), 4.0 * 0.125 / 2, 1e-9);   // a^2 T^3 / 2
  EXPECT_NEAR(d(6, 6), 0.01 * 0.25, 1e-12);      // (w T)^2
  EXPECT_NEAR(fn::wgs84::geodeticToNed(f.state().pos, s.pos).x(), 5.0, 0.01) << "held velocity";
  EXPECT_NE(f.bridgeGap(held, -1, 2.0, 0.1), fusion::estimation::Status::kOk);
}

// The heading Jacobian of an external heading sensor (yaw of C = (I + [psi x]) C_hat), checked
// through the innovation variance against a numerical derivative of the Euler yaw.
TEST(InsEkf, HeadingJacobianMatchesTheNumericalDerivativeOfTheYaw) {
  const fn::Quat q_hat = fn::quaternionFromEuler({0.1, 30 * fn::kDegToRad, 40 * fn::kDegToRad});
  Vec3 H;
  for (int i = 0; i < 3; ++i) {
    Vec3 d = Vec3::Zero();
    d(i) = 1e-6;
    auto yaw = [&](const Vec3& psi) {
      const fn::Mat3 C = (fn::Mat3::Identity() + fn::skew(psi)) * q_hat.toRotationMatrix();
      return std::atan2(C(1, 0), C(0, 0));
    };
    H(i) = (yaw(d) - yaw(-d)) / 2e-6;
  }
  fn::InsEkf f(fn::InsEkfConfig{});
  fn::InsState s{fn::wgs84::fromDegrees(47, 8, 400), Vec3::Zero(), q_hat};
  f.initialize(s, Vec3::Zero(), Vec3::Zero());
  fn::InsEkf::Cov P = fn::InsEkf::Cov::Identity() * 1e-6;
  P.block<3, 3>(6, 6) << 1e-4, 3e-5, 2e-5, 3e-5, 2e-4, -1e-5, 2e-5, -1e-5, 3e-4;  // correlated
  ASSERT_EQ(f.reset(s, Vec3::Zero(), Vec3::Zero(), P), fusion::estimation::Status::kOk);
  const double R = 1e-4, y = 0.01;
  const auto r = f.updateHeading(fn::eulerFromQuaternion(q_hat).yaw + y, R);
  ASSERT_EQ(r.status, fusion::estimation::Status::kOk);
  const double S = H.dot(P.block<3, 3>(6, 6) * H) + R;
  EXPECT_NEAR(y * y / r.nis, S, 1e-4 * S);
}

// The smoother's record file round-trips, refuses a foreign or cut file, and the backward pass
// over records without information between them (identity transition, prior = posterior)
// leaves every estimate as it was.
TEST(InsSmoother, RecordsRoundTripAndAnUninformativeChainSmoothsToItself) {
  fn::InsEkf f(fn::InsEkfConfig{});
  fn::InsState s{fn::wgs84::fromDegrees(47, 8, 400), Vec3(3, 1, 0), fn::Quat::Identity()};
  f.initialize(s, Vec3(1e-4, 0, 0), Vec3(0, 0.01, 0));
  std::vector<fn::SmootherRecord> in(3);
  for (int k = 0; k < 3; ++k) {
    in[k].prior = in[k].posterior = fn::estimateOf(f, k * 100'000'000);
    in[k].output = k != 1;
  }
  std::stringstream io;
  fusion::runlog::writeSmootherHeader(io);
  for (const auto& r : in)
    fusion::runlog::writeSmootherRecord(io, r);
  const auto out = fusion::runlog::readSmootherRecords(io, "mem");
  ASSERT_EQ(out.size(), 3u);
  EXPECT_EQ(out[2].posterior.t_ns, 200'000'000);
  EXPECT_FALSE(out[1].output);
  EXPECT_TRUE(out[0].posterior.P.isApprox(in[0].posterior.P));
  EXPECT_NEAR(out[0].prior.s.v_n.x(), 3.0, 1e-15);
  std::vector<fn::NavEstimate> sm;
  ASSERT_EQ(fn::smooth(out, &sm), fusion::estimation::Status::kOk);
  ASSERT_EQ(sm.size(), 3u);
  for (const auto& e : sm) {
    EXPECT_TRUE(e.P.isApprox(in[0].posterior.P, 1e-9));
    EXPECT_NEAR(fn::wgs84::geodeticToNed(e.s.pos, s.pos).norm(), 0, 1e-9);
  }
  std::string cut = io.str();
  std::stringstream shortened(cut.substr(0, cut.size() - 100));
  EXPECT_THROW(fusion::runlog::readSmootherRecords(shortened, "cut"), std::runtime_error);
  std::stringstream foreign("t_ns,lat_deg\n1,2\n");
  EXPECT_THROW(fusion::runlog::readSmootherRecords(foreign, "csv"), std::runtime_error);
}

// A magnetometer-only filter at rest (no position or velocity aiding: its tilt and forward
// velocity are unobservable) fed noisy headings from its own tilt keeps its tilt: the Jacobian's
// field is the reference, not the noisy sample (which biased K y by the noise squared and drove
// the tilt 9 deg off in 20 s, 6 sigma, before the fix), and the errors stay inside 3 sigma.
TEST(InsEkf, MagnetometerHeadingsFromItsOwnTiltDoNotDriveTheTiltAtRest) {
  const auto pos = fn::wgs84::fromDegrees(47.4, 8.5, 490);
  const fn::Quat q =
      fn::quaternionFromEuler({30 * fn::kDegToRad, 0.5 * fn::kDegToRad, -0.3 * fn::kDegToRad});
  const double incl = 63.5 * fn::kDegToRad, decl = 2.8 * fn::kDegToRad;
  const Vec3 m_n =
      48 * Vec3(std::cos(incl) * std::cos(decl), std::cos(incl) * std::sin(decl), std::sin(incl));
  const fn::Mat3 C_bn = q.toRotationMatrix().transpose();
  const fn::InertialSample s{C_bn * fn::earthRateNed(pos.lat_rad),
                             C_bn * (-fn::wgs84::gravityNed(pos.lat_rad, pos.h_m))};
  fn::InsEkfConfig c;
  c.noise.gyro_noise_density = 0.005 * fn::kDegToRad;
  fn::InsEkf f(c);
  f.initialize({pos, Vec3::Zero(), q}, Vec3::Zero(), Vec3::Zero());
  std::mt19937 rng(1);
  std::normal_distribution<double> n(0, 0.35);  // uT per sample, 50 Hz
  double worst_sigmas = 0, worst_deg = 0;
  for (int k = 1; k <= 3000; ++k) {
    ASSERT_EQ(f.predict(s, s, 0.01), fusion::estimation::Status::kOk);
    if (k % 2) continue;
    const Vec3 m_b = C_bn * m_n + Vec3(n(rng), n(rng), n(rng));
    const fn::EulerZYX e = fn::eulerFromQuaternion(f.state().q_nb);
    fn::CompassSolution cs;
    ASSERT_EQ(fn::headingFromTilt({e.roll, e.pitch}, m_b, decl, cs),
              fusion::estimation::Status::kOk);
    f.updateMagneticHeading(cs.heading_rad, std::pow(2 * fn::kDegToRad, 2), m_n);
    const Vec3 err = fn::rotationVectorFromQuaternion(q * f.state().q_nb.conjugate());
    for (int i = 0; i < 3; ++i) {
      worst_sigmas =
          std::max(worst_sigmas, std::abs(err(i)) / std::sqrt(f.covariance()(6 + i, 6 + i)));
      if (i < 2) worst_deg = std::max(worst_deg, std::abs(err(i)) / fn::kDegToRad);  // tilt
    }
  }
  EXPECT_LT(worst_sigmas, 3.0);
  EXPECT_LT(worst_deg, 0.5);
}

// The non-holonomic constraint with its own sideways and vertical sigmas: each component is
// corrected by its own weight (a Kalman gain of P / (P + R) per axis at this geometry), and the
// one-sigma form is the two-sigma form with both equal.
TEST(InsEkf, NonHolonomicSidewaysAndVerticalSigmasWeighTheirOwnAxis) {
  fn::InsEkfConfig c;
  c.initial.velocity_mps = 0.3;
  c.initial.tilt_rad = c.initial.heading_rad = 1e-5;  // the velocity alone takes the correction
  fn::InsEkf f(c);
  // heading north at 10 m/s, but 0.2 m/s east and 0.2 m/s down: both violate the constraint
  fn::InsState s{fn::wgs84::fromDegrees(47, 8, 400), Vec3(10, 0.2, 0.2), fn::Quat::Identity()};
  fn::InsEkf same = f;
  f.initialize(s, Vec3::Zero(), Vec3::Zero());
  same.initialize(s, Vec3::Zero(), Vec3::Zero());
  fn::InsEkf one = same;
  ASSERT_TRUE(f.updateNonHolonomic(1.0, 0.03).accepted);
  const Vec3 v = f.state().q_nb.toRotationMatrix().transpose() * f.state().v_n;
  EXPECT_GT(std::abs(v.y()), 0.15)
      << "a loose sideways constraint hardly moves the sideways velocity";
  EXPECT_LT(std::abs(v.z()), 0.01) << "a tight vertical one brings the vertical velocity to ~0";
  ASSERT_TRUE(same.updateNonHolonomic(0.1, 0.1).accepted);
  ASSERT_TRUE(one.updateNonHolonomic(0.1).accepted);
  EXPECT_EQ(same.state().v_n, one.state().v_n);
  EXPECT_EQ(same.covariance(), one.covariance());
}
