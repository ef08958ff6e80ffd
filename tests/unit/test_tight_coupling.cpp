// Tightly coupled INS/GNSS (core/gnss/tight_coupling) on a simulated drive with a simulated GPS
// constellation (core/gnss/constellation): consistency over Monte-Carlo seeds, and with only
// three satellites visible for 60 s the horizontal error against the loosely coupled filter,
// which has no fix then. Both filters see the same IMU and the same raw measurements; the loosely
// coupled one fuses the single-point fixes (position and Doppler velocity) made from them.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <random>

#include "fusion/estimation/consistency.hpp"
#include "fusion/gnss/constellation.hpp"
#include "fusion/gnss/spp.hpp"
#include "fusion/gnss/tight_coupling.hpp"
#include "fusion/nav/ins_ekf.hpp"
#include "fusion/sim/sensor_sim.hpp"
#include "sim_drive.hpp"

namespace fn = fusion::nav;
namespace fs = fusion::sim;
namespace fg = fusion::gnss;
using fn::Vec3;

namespace {

struct Options {
  uint64_t seed = 1;
  bool tight = true;
  double few_from_s = 60, few_to_s = 120;  // window with only `few` satellites
  int few = 3;
};

struct Outcome {
  std::vector<double> nees;  // 9-dof, per GNSS epoch after 10 s
  double window_max_h = 0, window_rms_h = 0, rms_h = 0;
  int window_epochs = 0, fixes_in_window = 0, rejected = 0, clock_jumps = 0;
  double clock_error_m = 0;
};

Outcome run(const Options& o) {
  const fs::TrajectoryConfig traj = fusion::test::testDrive();
  fs::ImuSimConfig ic;
  ic.rate_hz = 100;
  ic.seed = o.seed;
  ic.gyro.noise.white_density = 0.005 * fn::kDegToRad;
  ic.gyro.errors.bias = Vec3(0.02, -0.01, 0.015) * fn::kDegToRad;
  ic.accel.noise.white_density = 0.0006;
  ic.accel.errors.bias = Vec3(0.02, -0.015, 0.03);
  fs::ImuSim imu(traj, ic);
  fs::Trajectory truth_traj(traj);

  fg::ConstellationConfig cc;
  cc.seed = o.seed;
  cc.phase_rad = 0.37 * static_cast<double>(o.seed);  // another sky per seed
  fg::ConstellationSim sky(cc);
  const Vec3 lever(0.5, 0.0, -1.2);

  fn::InsEkfConfig fc;
  fc.noise.gyro_noise_density = 0.005 * fn::kDegToRad;
  fc.noise.accel_noise_density = 0.0006;
  fc.noise.gyro_bias_random_walk = 1e-7;
  fc.noise.accel_bias_random_walk = 1e-6;
  fc.initial = {1.0, 0.1, 0.005, 0.02, 5e-4, 0.05};
  fc.lever_arm_b = lever;
  fn::InsEkf f(fc);

  fs::ImuSample s;
  fs::TruthState truth;
  imu.next(s, &truth);
  std::mt19937_64 rng(o.seed * 7919 + 1);
  std::normal_distribution<double> nd;
  fn::InsState x0{truth.pos, truth.v_n, truth.q_nb};
  x0.pos = fn::wgs84::nedToGeodetic(Vec3(nd(rng), nd(rng), nd(rng)) * 1.0, truth.pos);
  x0.v_n += Vec3(nd(rng), nd(rng), nd(rng)) * 0.1;
  x0.q_nb =
      fn::quaternionFromRotationVector(Vec3(nd(rng) * 0.005, nd(rng) * 0.005, nd(rng) * 0.02)) *
      truth.q_nb;
  f.initialize(x0, Vec3::Zero(), Vec3::Zero());

  fg::SppConfig spp;
  spp.ionosphere = fg::IonosphereModel::kNone;
  spp.troposphere = fg::TroposphereModel::kNone;
  spp.code_sigma_floor_m = cc.code_sigma_m;
  spp.code_sigma_elevation_m = 0.0;
  spp.code_bias_sigma_m = 0.0;
  spp.ura_in_weights = false;
  spp.range_rate_sigma_mps = cc.range_rate_sigma_mps;
  spp.elevation_mask_rad = cc.elevation_mask_rad;
  fg::TightCouplingConfig tc;
  tc.elevation_mask_rad = cc.elevation_mask_rad;
  tc.clock_noise = cc.clock_noise;

  fn::InertialSample prev{s.gyro_radps, s.accel_mps2};
  int64_t prev_t = s.t_ns;
  int64_t next_gnss_ns = 1'000'000'000;
  Outcome out;
  double se = 0, se_w = 0;
  int n = 0;
  Eigen::Vector3d seed_pos = fn::wgs84::geodeticToEcef(truth.pos);
  while (imu.next(s, &truth)) {
    const fn::InertialSample cur{s.gyro_radps, s.accel_mps2};
    f.predict(prev, cur, (s.t_ns - prev_t) * 1e-9);
    prev = cur;
    prev_t = s.t_ns;
    if (s.t_ns < next_gnss_ns) continue;
    next_gnss_ns += 1'000'000'000;
    const double t = s.t_ns * 1e-9;
    // The antenna's true position and velocity (ECEF) at this IMU sample.
    const fn::Mat3 C = truth.q_nb.toRotationMatrix();
    const auto ant = fn::wgs84::nedToGeodetic(C * lever, truth.pos);
    const Eigen::Vector3d r_e = fn::wgs84::geodeticToEcef(ant);
    const fn::Mat3 C_en = fn::wgs84::nedFromEcefRotation(ant.lat_rad, ant.lon_rad).transpose();
    const Eigen::Vector3d v_e = C_en * (truth.v_n + C * truth.w_nb_b.cross(lever));
    const bool few = t >= o.few_from_s && t < o.few_to_s;
    const fg::ObsEpoch epoch = sky.measure(t, r_e, v_e, few ? o.few : -1);
    const fg::SppSolution sol = fg::solveSpp(epoch, sky.navigation(), spp, seed_pos);
    if (sol.valid) seed_pos = sol.position_ecef_m;
    if (o.tight) {
      const auto obs = fg::observationsFromSpp(sol, cc.range_rate_sigma_mps);
      std::vector<fg::RangeObservation> exact = obs;
      for (auto& x : exact)
        x.pseudorange_variance_m2 = cc.code_sigma_m * cc.code_sigma_m;
      const auto r = fg::fuseRanges(f, exact, tc);
      out.rejected += r.pseudoranges_rejected + r.range_rates_rejected;
      out.clock_jumps += r.clock_jump;
    } else if (sol.valid) {
      const auto g = fn::wgs84::ecefToGeodetic(sol.position_ecef_m);
      f.updatePosition(g, sol.positionCovarianceNed());
      if (sol.velocity_valid) f.updateVelocity(sol.velocityNed(), sol.velocityCovarianceNed());
      if (few) ++out.fixes_in_window;
    }
    const Vec3 e = fn::wgs84::geodeticToNed(truth.pos, f.state().pos);
    const double eh = std::hypot(e.x(), e.y());
    if (t > 10) {
      fusion::estimation::Vec<9> err;
      err.segment<3>(0) = e;
      err.segment<3>(3) = truth.v_n - f.state().v_n;
      err.segment<3>(6) = fn::rotationVectorFromQuaternion(truth.q_nb * f.state().q_nb.conjugate());
      const fusion::estimation::Mat<9, 9> P = f.covariance().topLeftCorner<9, 9>();
      out.nees.push_back(err.dot(P.ldlt().solve(err)));
      se += eh * eh;
      ++n;
    }
    if (few) {
      out.window_max_h = std::max(out.window_max_h, eh);
      se_w += eh * eh;
      ++out.window_epochs;
    }
  }
  out.rms_h = std::sqrt(se / n);
  out.window_rms_h = std::sqrt(se_w / out.window_epochs);
  if (o.tight) out.clock_error_m = f.receiverClock()(0) - sky.clockBias_m();
  return out;
}

}  // namespace

TEST(TightCoupling, ThreeSatellitesForSixtySecondsKeepTheInsWellBelowTheLooselyCoupledDrift) {
  double tight_max = 0, loose_max = 0, tight_rms = 0, loose_rms = 0;
  const int seeds = 5;
  for (int k = 0; k < seeds; ++k) {
    Options o;
    o.seed = 300 + static_cast<uint64_t>(k);
    const Outcome t = run(o);
    o.tight = false;
    const Outcome l = run(o);
    EXPECT_EQ(l.fixes_in_window, 0);  // three satellites: no single-point fix
    std::printf(
        "seed %llu, 3 satellites in 60..120 s: horizontal error max / RMS  tight %.2f / "
        "%.2f m, loose %.2f / %.2f m; whole drive RMS tight %.2f, loose %.2f m; tight "
        "rejected %d, clock error %.2f m\n",
        static_cast<unsigned long long>(o.seed), t.window_max_h, t.window_rms_h, l.window_max_h,
        l.window_rms_h, t.rms_h, l.rms_h, t.rejected, t.clock_error_m);
    tight_max = std::max(tight_max, t.window_max_h);
    loose_max = std::max(loose_max, l.window_max_h);
    tight_rms += t.window_rms_h / seeds;
    loose_rms += l.window_rms_h / seeds;
  }
  std::printf(
      "over %d seeds, 60 s with 3 satellites: tightly coupled horizontal RMS %.2f m "
      "(worst %.2f m), loosely coupled %.2f m (worst %.2f m)\n",
      seeds, tight_rms, tight_max, loose_rms, loose_max);
  EXPECT_LT(tight_rms, loose_rms / 3);
  EXPECT_LT(tight_max, loose_max / 2);
}

TEST(TightCoupling, IsConsistentOverTwentySeeds) {
  const int runs = 20;
  std::vector<double> avg;
  int rejected = 0;
  for (int k = 0; k < runs; ++k) {
    Options o;
    o.seed = 500 + static_cast<uint64_t>(k);
    const Outcome r = run(o);
    if (avg.empty()) avg.assign(r.nees.size(), 0.0);
    for (std::size_t i = 0; i < avg.size() && i < r.nees.size(); ++i)
      avg[i] += r.nees[i] / runs;
    rejected += r.rejected;
    EXPECT_LT(std::abs(r.clock_error_m), 10.0);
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
      "tightly coupled, 20 seeds: mean NEES %.2f (95 %% bounds of a 20-run mean "
      "%.2f..%.2f), %.1f %% of epochs inside, %d measurements rejected\n",
      grand, b.lower, b.upper, 100 * fraction, rejected);
  EXPECT_GE(fraction, 0.85);
  EXPECT_GE(grand, b.lower);
  EXPECT_LE(grand, b.upper);
}

// keepHighestSatellites (a real sky cut to a few satellites, the gnss driver's few_satellites_s)
// keeps the same satellites as the simulated sky's own limit, which picks them by their true
// elevation: over many epochs and skies, for 3 and 4 kept; a solution of the kept three has no
// fix.
TEST(TightCoupling, KeepHighestSatellitesKeepsThoseTheSimulatedSkyKeeps) {
  int compared = 0;
  for (uint64_t seed = 1; seed <= 5; ++seed) {
    fg::ConstellationConfig cc;
    cc.seed = seed;
    cc.phase_rad = 0.37 * static_cast<double>(seed);
    fg::ConstellationSim sky(cc);
    fg::SppConfig spp;
    spp.ionosphere = fg::IonosphereModel::kNone;
    spp.troposphere = fg::TroposphereModel::kNone;
    spp.ura_in_weights = false;
    spp.raim = false;  // every satellite of the full solution used
    const Eigen::Vector3d r_e =
        fn::wgs84::geodeticToEcef(fn::wgs84::fromDegrees(40.0 + seed, -105.0, 1600.0));
    for (int k = 0; k < 20; ++k) {
      const double t = 30.0 * k;
      const fg::ObsEpoch all = sky.measure(t, r_e, Eigen::Vector3d::Zero(), -1);
      const fg::SppSolution sol = fg::solveSpp(all, sky.navigation(), spp, r_e);
      ASSERT_TRUE(sol.valid) << sol.problem;
      for (int keep : {3, 4}) {
        const fg::ObsEpoch expected = sky.measure(t, r_e, Eigen::Vector3d::Zero(), keep);
        const fg::ObsEpoch kept = fg::keepHighestSatellites(all, sol, keep);
        ASSERT_EQ(kept.sats.size(), static_cast<std::size_t>(keep));
        std::vector<int> a, b;
        for (const auto& s : kept.sats)
          a.push_back(s.prn);
        for (const auto& s : expected.sats)
          b.push_back(s.prn);
        std::sort(a.begin(), a.end());
        std::sort(b.begin(), b.end());
        EXPECT_EQ(a, b) << "seed " << seed << " t " << t << " keep " << keep;
        ++compared;
        if (keep == 3) {
          const fg::SppSolution three = fg::solveSpp(kept, sky.navigation(), spp, r_e);
          EXPECT_FALSE(three.valid);
          EXPECT_EQ(three.satellites.size(), 3u);
        }
      }
    }
  }
  EXPECT_EQ(compared, 200);
}

// A satellite whose every pseudorange the gate refuses while the others fit (the reset rule
// never fires: they pass) is re-acquired after refusals_to_reacquire epochs in a row when the
// others cannot fix position and clock without it (4 satellites in all): the covariance scaled by
// its NIS and the range fused, once, the satellite named. With 5 or more, the others outvote it:
// it stays refused. Without the caller's refusal record it stays refused too.
TEST(TightCoupling, ASatelliteRefusedEpochAfterEpochIsReacquiredOnlyWhenTheOthersNeedIt) {
  struct Case {
    int keep;  // satellites kept per epoch (-1: all)
    bool record;
    int reacquired_at;  // epoch, or -1
  };
  for (const Case c : {Case{4, true, 11}, Case{-1, true, -1}, Case{4, false, -1}}) {
    SCOPED_TRACE("keep " + std::to_string(c.keep) + (c.record ? " with" : " without") +
                 " the refusal record");
    fg::ConstellationConfig cc;
    cc.seed = 3;
    cc.clock_drift_mps = 0;
    cc.clock_noise = fn::ReceiverClockNoise{1e-6, 1e-9};
    fg::ConstellationSim sky(cc);
    fg::SppConfig spp;
    spp.ionosphere = fg::IonosphereModel::kNone;
    spp.troposphere = fg::TroposphereModel::kNone;
    spp.ura_in_weights = false;
    spp.raim = false;
    const auto truth = fn::wgs84::fromDegrees(40.0, -105.0, 1600.0);
    const Eigen::Vector3d r_e = fn::wgs84::geodeticToEcef(truth);
    fn::InsEkfConfig fc;
    fc.initial = {1.0, 0.1, 0.005, 0.02, 5e-4, 0.05};
    fn::InsEkf f(fc);
    f.initialize(fn::InsState{truth, Vec3::Zero(), Eigen::Quaterniond::Identity()}, Vec3::Zero(),
                 Vec3::Zero());
    fg::TightCouplingConfig tc;
    tc.clock_noise = cc.clock_noise;
    tc.use_range_rates = false;
    fg::RangeRefusals refusals;
    int bad_prn = 0, reacquired_at = -1, refused_before = 0;
    for (int k = 0; k < 14; ++k) {
      const fg::ObsEpoch all = sky.measure(1.0 * k, r_e, Eigen::Vector3d::Zero(), c.keep);
      const fg::SppSolution sol = fg::solveSpp(all, sky.navigation(), spp, r_e);
      ASSERT_TRUE(sol.valid) << sol.problem;
      auto obs = fg::observationsFromSpp(sol, cc.range_rate_sigma_mps);
      ASSERT_GE(obs.size(), c.keep < 0 ? 5u : 4u);
      for (auto& o : obs)
        o.pseudorange_variance_m2 = cc.code_sigma_m * cc.code_sigma_m;
      if (k > 0) {  // from the second epoch on (the first starts the clock), one 40 m off
        bad_prn = obs[0].prn;
        obs[0].pseudorange_m += 40.0;
      }
      const auto r = fg::fuseRanges(f, obs, tc, c.record ? &refusals : nullptr);
      if (k == 0) continue;
      for (const auto& [prn, lambda] : r.reacquired) {
        EXPECT_EQ(prn, bad_prn);
        EXPECT_GT(lambda, 100.0);
        EXPECT_EQ(reacquired_at, -1) << "re-acquired twice";
        reacquired_at = k;
      }
      if (reacquired_at < 0) refused_before += r.pseudoranges_rejected;
    }
    EXPECT_EQ(reacquired_at, c.reacquired_at);
    EXPECT_EQ(refused_before, c.reacquired_at < 0 ? 13 : tc.refusals_to_reacquire);
  }
}

// "In a row" is epoch after epoch: a refused satellite that drops out of one epoch starts its
// count again, so 9 refusals, a missing epoch and 9 more re-acquire nothing; 10 in a row do.
TEST(TightCoupling, AMissingEpochRestartsASatellitesRefusalCount) {
  fg::ConstellationConfig cc;
  cc.seed = 3;
  cc.clock_drift_mps = 0;
  cc.clock_noise = fn::ReceiverClockNoise{1e-6, 1e-9};
  fg::ConstellationSim sky(cc);
  fg::SppConfig spp;
  spp.ionosphere = fg::IonosphereModel::kNone;
  spp.troposphere = fg::TroposphereModel::kNone;
  spp.ura_in_weights = false;
  spp.raim = false;
  const auto truth = fn::wgs84::fromDegrees(40.0, -105.0, 1600.0);
  const Eigen::Vector3d r_e = fn::wgs84::geodeticToEcef(truth);
  fn::InsEkfConfig fc;
  fc.initial = {1.0, 0.1, 0.005, 0.02, 5e-4, 0.05};
  fn::InsEkf f(fc);
  f.initialize(fn::InsState{truth, Vec3::Zero(), Eigen::Quaterniond::Identity()}, Vec3::Zero(),
               Vec3::Zero());
  fg::TightCouplingConfig tc;
  tc.clock_noise = cc.clock_noise;
  tc.use_range_rates = false;
  fg::RangeRefusals refusals;
  int reacquired_at = -1;
  for (int k = 0; k < 31; ++k) {
    const fg::ObsEpoch e = sky.measure(1.0 * k, r_e, Eigen::Vector3d::Zero(), 4);
    const fg::SppSolution sol = fg::solveSpp(e, sky.navigation(), spp, r_e);
    ASSERT_TRUE(sol.valid) << sol.problem;
    auto obs = fg::observationsFromSpp(sol, cc.range_rate_sigma_mps);
    ASSERT_EQ(obs.size(), 4u);
    for (auto& o : obs)
      o.pseudorange_variance_m2 = cc.code_sigma_m * cc.code_sigma_m;
    if (k > 0) obs[0].pseudorange_m += 40.0;  // epochs 1..9 and 11..: one satellite 40 m off
    if (k == 10) obs.erase(obs.begin());      // epoch 10: that satellite missing
    const auto r = fg::fuseRanges(f, obs, tc, &refusals);
    if (!r.reacquired.empty() && reacquired_at < 0) reacquired_at = k;
  }
  // Refused at 1..9 (9 in a row), missing at 10, refused at 11..20 (10 in a row): re-acquired
  // at 21, not at 11.
  EXPECT_EQ(reacquired_at, 21);
}
