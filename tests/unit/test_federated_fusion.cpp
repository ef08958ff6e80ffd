// The federated fusion step (core/nav/federated.hpp) in a Monte-Carlo run of the default
// architecture without middleware: a GNSS-aided local and a magnetometer + non-holonomic local,
// beta = 0.5 each, fused every second; no-reset and fusion-reset modes.
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "fusion/estimation/consistency.hpp"
#include "fusion/nav/compass.hpp"
#include "fusion/nav/federated.hpp"
#include "fusion/sim/sensor_sim.hpp"
#include "sim_drive.hpp"

namespace fn = fusion::nav;
namespace fs = fusion::sim;
using fn::Vec3;

namespace {

struct Errors {
  std::vector<double> nees_master;  // per fusion epoch
  double se_master = 0, se_gnss = 0, se_mag = 0;
  int n = 0;
};

double nees9(const fn::NavEstimate& e, const fs::TruthState& t) {
  fusion::estimation::Vec<9> d;
  d.segment<3>(0) = fn::wgs84::geodeticToNed(t.pos, e.s.pos);
  d.segment<3>(3) = t.v_n - e.s.v_n;
  d.segment<3>(6) = fn::rotationVectorFromQuaternion(t.q_nb * e.s.q_nb.conjugate());
  const fusion::estimation::Mat<9, 9> P = e.P.topLeftCorner<9, 9>();
  return d.dot(P.ldlt().solve(d));
}
double horizontal2(const fn::NavEstimate& e, const fs::TruthState& t) {
  return fn::wgs84::geodeticToNed(t.pos, e.s.pos).head<2>().squaredNorm();
}

Errors run(uint64_t seed, bool fusion_reset) {
  const auto traj = fusion::test::testDrive();
  fs::ImuSimConfig ic;
  ic.rate_hz = 100;
  ic.seed = seed;
  ic.gyro.noise.white_density = 0.005 * fn::kDegToRad;
  ic.gyro.errors.bias = Vec3(0.02, -0.01, 0.015) * fn::kDegToRad;
  ic.accel.noise.white_density = 0.0006;
  ic.accel.errors.bias = Vec3(0.02, -0.015, 0.03);
  fs::GnssSimConfig gc;
  gc.seed = seed;
  fs::MagSimConfig mc;
  mc.seed = seed;
  mc.rate_hz = 10;
  mc.intensity_uT = 48;
  mc.inclination_rad = 63.5 * fn::kDegToRad;
  mc.triad.noise.white_density = 0.1;  // 0.1 uT/sqrt(Hz) at 10 Hz: 0.32 uT per sample
  fs::ImuSim imu(traj, ic);
  fs::GnssSim gnss(traj, gc);
  fs::MagSim mag(traj, mc);

  fn::InsEkfConfig fc;
  fc.noise.gyro_noise_density = 0.005 * fn::kDegToRad;
  fc.noise.accel_noise_density = 0.0006;
  fc.noise.gyro_bias_random_walk = 1e-7;
  fc.noise.accel_bias_random_walk = 1e-6;
  fc.initial = {1.0, 0.1, 0.005, 0.02, 5e-4, 0.05};
  fc.beta = 0.5;
  fn::InsEkf local_gnss(fc), local_mag(fc);

  fs::ImuSample s;
  fs::TruthState truth;
  imu.next(s, &truth);
  std::mt19937_64 rng(seed * 31 + 7);
  std::normal_distribution<double> nd;
  fn::InsState x0{truth.pos, truth.v_n, truth.q_nb};
  x0.pos = fn::wgs84::nedToGeodetic(Vec3(nd(rng), nd(rng), nd(rng)), truth.pos);
  x0.v_n += Vec3(nd(rng), nd(rng), nd(rng)) * 0.1;
  x0.q_nb =
      fn::quaternionFromRotationVector(Vec3(nd(rng) * 0.005, nd(rng) * 0.005, nd(rng) * 0.02)) *
      truth.q_nb;
  local_gnss.initialize(x0, Vec3::Zero(), Vec3::Zero());
  local_mag.initialize(x0, Vec3::Zero(), Vec3::Zero());

  fs::GnssSample g;
  fs::MagSample m;
  bool have_g = gnss.next(g), have_m = mag.next(m);
  fn::InertialSample prev{s.gyro_radps, s.accel_mps2};
  int64_t prev_t = s.t_ns;
  Errors e;
  const double heading_var = std::pow(0.32 / (48 * std::cos(63.5 * fn::kDegToRad)), 2);
  while (imu.next(s, &truth)) {
    const fn::InertialSample cur{s.gyro_radps, s.accel_mps2};
    const double dt = (s.t_ns - prev_t) * 1e-9;
    local_gnss.predict(prev, cur, dt);
    local_mag.predict(prev, cur, dt);
    prev = cur;
    prev_t = s.t_ns;
    while (have_g && g.t_ns <= s.t_ns) {
      local_gnss.updatePosition(g.pos,
                                fn::Mat3(g.pos_std_m.array().square().matrix().asDiagonal()));
      local_gnss.updateVelocity(g.v_n,
                                fn::Mat3(g.vel_std_mps.array().square().matrix().asDiagonal()));
      have_g = gnss.next(g);
    }
    while (have_m && m.t_ns <= s.t_ns) {
      const fn::EulerZYX att = fn::eulerFromQuaternion(local_mag.state().q_nb);
      fn::CompassSolution cs;
      if (fn::headingFromTilt({att.roll, att.pitch}, m.field_uT, 0.0, cs) ==
          fusion::estimation::Status::kOk)
        local_mag.updateMagneticHeading(
            cs.heading_rad, heading_var,
            fs::magneticFieldNed(mc.intensity_uT, mc.inclination_rad, mc.declination_rad));
      local_mag.updateNonHolonomic(0.1);
      have_m = mag.next(m);
    }
    if (s.t_ns % 1'000'000'000 == 0 && s.t_ns >= 10'000'000'000) {
      const fn::NavEstimate a = fn::estimateOf(local_gnss, s.t_ns),
                            b = fn::estimateOf(local_mag, s.t_ns);
      fn::NavEstimate f;
      EXPECT_EQ(fn::fuseEstimates({&a, &b}, &f), fusion::estimation::Status::kOk);
      e.nees_master.push_back(nees9(f, truth));
      e.se_master += horizontal2(f, truth);
      e.se_gnss += horizontal2(a, truth);
      e.se_mag += horizontal2(b, truth);
      ++e.n;
      if (fusion_reset) {
        local_gnss.reset(f.s, f.bg, f.ba, f.P / fc.beta);
        local_mag.reset(f.s, f.bg, f.ba, f.P / fc.beta);
      }
    }
  }
  return e;
}

void monteCarlo(bool fusion_reset, const char* what) {
  const int runs = 20;
  std::vector<double> avg;
  double rm = 0, rg = 0, rmag = 0;
  for (int k = 0; k < runs; ++k) {
    const Errors e = run(200 + static_cast<uint64_t>(k), fusion_reset);
    if (avg.empty()) avg.assign(e.nees_master.size(), 0);
    for (std::size_t i = 0; i < avg.size(); ++i)
      avg[i] += e.nees_master[i] / runs;
    rm += std::sqrt(e.se_master / e.n) / runs;
    rg += std::sqrt(e.se_gnss / e.n) / runs;
    rmag += std::sqrt(e.se_mag / e.n) / runs;
  }
  const auto b = fusion::estimation::averageChiSquareBounds(9, runs, 0.95);
  double grand = 0;
  int inside = 0;
  for (double v : avg) {
    grand += v / static_cast<double>(avg.size());
    inside += v >= b.lower && v <= b.upper;
  }
  std::printf(
      "%s, 20 seeds: master mean NEES %.2f (95 %% bounds %.2f..%.2f; %.0f %% of epochs "
      "inside), horizontal RMSE master %.3f, GNSS local %.3f, mag local %.3f m\n",
      what, grand, b.lower, b.upper, 100.0 * inside / static_cast<double>(avg.size()), rm, rg,
      rmag);
  // Conservative by construction (beta = 0.5 each): the mean may fall below the lower bound but
  // never above the upper one; an overconfident master would.
  EXPECT_LE(grand, b.upper);
  EXPECT_GT(grand, 1.0);
  EXPECT_LE(rm, std::min(rg, rmag) * 1.02);  // no worse than the best local
}

}  // namespace

TEST(FederatedFusion, NoResetMasterIsConservativeAndNoWorseThanTheBestLocalOver20Seeds) {
  monteCarlo(false, "no-reset");
}

TEST(FederatedFusion, FusionResetMasterIsConservativeAndNoWorseThanTheBestLocalOver20Seeds) {
  monteCarlo(true, "fusion-reset");
}

TEST(FederatedFusion, TwoEqualIndependentEstimatesHalveTheCovariance) {
  fn::NavEstimate a;
  a.s.pos = fn::wgs84::fromDegrees(10, 20, 30);
  a.P = fn::InsEkf::Cov::Identity() * 4.0;
  fn::NavEstimate b = fn::applyError(a, fn::ErrorVector::Constant(0.2));
  fn::NavEstimate f;
  ASSERT_EQ(fn::fuseEstimates({&a, &b}, &f), fusion::estimation::Status::kOk);
  EXPECT_TRUE(f.P.isApprox(fn::InsEkf::Cov::Identity() * 2.0));
  const fn::ErrorVector mid = fn::errorDifference(f, a);
  EXPECT_NEAR(mid(0), 0.1, 1e-9);    // halfway in position
  EXPECT_NEAR(mid(12), 0.1, 1e-12);  // and in the accelerometer bias
  a.P(0, 0) = -1;
  EXPECT_EQ(fn::fuseEstimates({&a, &b}, &f), fusion::estimation::Status::kNotPositiveDefinite);
  EXPECT_EQ(fn::fuseEstimates({}, &f), fusion::estimation::Status::kDimensionMismatch);
}
