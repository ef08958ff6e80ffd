// core/nav Ahrs: gyro-propagated attitude with accelerometer and magnetometer corrections, on
// synthetic data with known answers (IMU 100 Hz plus 0.37 ms with 0.4 ms jitter, magnetometer at
// its own 25 Hz clock) and on x-io's real recording against x-io Fusion's AHRS output.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <functional>
#include <random>
#include <sstream>
#include <string>
#include <vector>

#include "fusion/nav/ahrs.hpp"

namespace fn = fusion::nav;
using fn::Quat;
using fn::Vec3;

namespace {

constexpr double kDeg = M_PI / 180;
constexpr double kG = 9.80665;
const double kIncl = 65 * kDeg;
const Vec3 kField = 50.0 * Vec3(std::cos(kIncl), 0, std::sin(kIncl));  // NED, declination 0

double headingErrorDeg(const Quat& est, const Quat& truth) {
  return std::remainder(fn::eulerFromQuaternion(est).yaw - fn::eulerFromQuaternion(truth).yaw,
                        2 * M_PI) /
         kDeg;
}
// Tilt error: the angle between the estimated and true up directions.
double tiltErrorDeg(const Quat& est, const Quat& truth) {
  const Vec3 d(0, 0, 1);
  const Vec3 a = est.conjugate() * d, b = truth.conjugate() * d;
  return std::atan2(a.cross(b).norm(), a.dot(b)) / kDeg;
}

// A body moving through rates w(t) (body frame), with a linear acceleration a_n(t), sampled by
// an IMU (bias, white noise) and a magnetometer (white noise, optional disturbance field).
struct Motion {
  std::function<Vec3(double)> rate = [](double) { return Vec3::Zero(); };
  std::function<Vec3(double)> accel_n = [](double) { return Vec3::Zero(); };
  // Field seen in NED at t (a disturbance changes it).
  std::function<Vec3(double)> field_n = [](double) { return kField; };
  Quat q0 = Quat::Identity();
  Vec3 gyro_bias = Vec3::Zero();
  std::function<Vec3(double)> rate_error = [](double) { return Vec3::Zero(); };  // unmodelled
  double gyro_noise = 0.002, accel_noise = 0.03, mag_noise = 0.3;                // per sample
  double imu_hz = 100, mag_hz = 25;
};

struct SimRun {
  std::vector<double> t, heading_err, tilt_err, heading_var, tilt_var;
  std::vector<fn::AhrsEvent> mag_events;
  fn::AhrsState last;
  Quat last_truth;
};

SimRun simulate(const Motion& mo, fn::Ahrs& ahrs, double duration_s, unsigned seed = 7) {
  std::mt19937 rng(seed);
  std::normal_distribution<double> n01(0, 1);
  std::uniform_real_distribution<double> jit(-0.0004, 0.0004);
  auto noise = [&](double s) { return Vec3(s * n01(rng), s * n01(rng), s * n01(rng)); };
  SimRun run;
  Quat q = mo.q0;
  double t_truth = 0;
  const double dt_imu = 1 / mo.imu_hz, dt_mag = 1 / mo.mag_hz;
  double next_mag = 0.0113;
  for (int k = 0;; ++k) {
    const double t = 0.00037 + k * dt_imu + jit(rng);
    if (t > duration_s) break;
    // Truth to t in 1 ms steps (midpoint rate).
    while (t_truth < t) {
      const double h = std::min(0.001, t - t_truth);
      q = fn::integrateQuaternion(q, mo.rate(t_truth + h / 2), h);
      t_truth += h;
    }
    while (next_mag <= t) {  // magnetometer samples at their own clock, before this IMU sample
      const Vec3 m = q.conjugate() * mo.field_n(next_mag) + noise(mo.mag_noise);
      run.mag_events.push_back(ahrs.updateMag(std::llround(next_mag * 1e9), m));
      next_mag += dt_mag;
    }
    const Vec3 f = q.conjugate() * (mo.accel_n(t) - Vec3(0, 0, kG)) + noise(mo.accel_noise);
    const Vec3 w = mo.rate(t) + mo.gyro_bias + mo.rate_error(t) + noise(mo.gyro_noise);
    ahrs.updateImu(std::llround(t * 1e9), w, f);
    if (!ahrs.state().initialized) continue;
    run.t.push_back(t);
    run.heading_err.push_back(headingErrorDeg(ahrs.state().q_nb, q));
    run.tilt_err.push_back(tiltErrorDeg(ahrs.state().q_nb, q));
    run.heading_var.push_back(ahrs.state().heading_variance_rad2);
    run.tilt_var.push_back(ahrs.state().tilt_variance_rad2);
  }
  run.last = ahrs.state();
  run.last_truth = q;
  return run;
}

double maxAbsBetween(const SimRun& r, const std::vector<double>& v, double t0, double t1) {
  double m = 0;
  for (std::size_t i = 0; i < r.t.size(); ++i)
    if (r.t[i] >= t0 && r.t[i] < t1) m = std::max(m, std::abs(v[i]));
  return m;
}

// A slow, continuous tumble: every axis moves, no axis stays still.
Vec3 tumble(double t) {
  return Vec3(0.3 * std::sin(0.7 * t), 0.25 * std::sin(0.45 * t + 1), 0.4 * std::cos(0.3 * t));
}

}  // namespace

// The NEES of the heading and of the tilt (per axis) after t0.
std::pair<double, double> neesAfter(const SimRun& r, double t0) {
  double nh = 0, nt = 0;
  int n = 0;
  for (std::size_t i = 0; i < r.t.size(); ++i) {
    if (r.t[i] < t0) continue;
    nh += std::pow(r.heading_err[i] * kDeg, 2) / r.heading_var[i];
    nt += std::pow(r.tilt_err[i] * kDeg, 2) / (2 * r.tilt_var[i]);  // 2 axes
    ++n;
  }
  return {nh / n, nt / n};
}

// At rest with a tilt and a heading: the attitude converges to the truth, the gyro bias is
// learnt from the rest (1 deg/s per axis), and the reported sigmas are not optimistic.
TEST(Ahrs, AtRestFindsTheAttitudeAndTheGyroBias) {
  Motion mo;
  mo.q0 = fn::quaternionFromEuler({120 * kDeg, 8 * kDeg, -20 * kDeg});
  mo.gyro_bias = Vec3(1, -1, 1) * kDeg;
  fn::Ahrs ahrs;
  const SimRun r = simulate(mo, ahrs, 30);
  EXPECT_TRUE(r.last.stationary);
  EXPECT_LT((r.last.gyro_bias_radps - mo.gyro_bias).norm() / kDeg, 0.02);
  EXPECT_LT(std::abs(r.heading_err.back()), 0.5);
  EXPECT_LT(r.tilt_err.back(), 0.2);
  // The bias is known after stationary_time_s: from then on, errors stay small.
  EXPECT_LT(maxAbsBetween(r, r.heading_err, 5, 30), 1.5);
  EXPECT_LT(maxAbsBetween(r, r.tilt_err, 5, 30), 0.5);
  // Field reference learnt.
  EXPECT_NEAR(r.last.field_uT, 50, 0.5);
  EXPECT_NEAR(r.last.inclination_rad / kDeg, 65, 1);
}

// A continuous tumble with white sensor noise only: errors small, and the published variances
// cover them (mean of error^2 / variance per axis not above 2: honest or conservative).
TEST(Ahrs, TumblingErrorsAreCoveredByTheReportedVariances) {
  Motion mo;
  mo.rate = tumble;
  mo.gyro_bias = Vec3(0.3, 0.2, -0.4) * kDeg;
  fn::Ahrs ahrs;
  const SimRun r = simulate(mo, ahrs, 120);
  double nh = 0, nt = 0;
  int n = 0;
  for (std::size_t i = 0; i < r.t.size(); ++i) {
    if (r.t[i] < 20) continue;
    nh += std::pow(r.heading_err[i] * kDeg, 2) / r.heading_var[i];
    nt += std::pow(r.tilt_err[i] * kDeg, 2) / (2 * r.tilt_var[i]);  // 2 axes
    ++n;
  }
  std::printf("tumble: heading max %.2f deg, tilt max %.2f deg, NEES heading %.2f, tilt %.2f\n",
              maxAbsBetween(r, r.heading_err, 20, 120), maxAbsBetween(r, r.tilt_err, 20, 120),
              nh / n, nt / n);
  // The bias is learnt in motion (no rest here) with bias_time_constant_s.
  EXPECT_LT((r.last.gyro_bias_radps - mo.gyro_bias).norm() / kDeg, 0.1);
  EXPECT_LT(maxAbsBetween(r, r.heading_err, 20, 120), 3.0);
  EXPECT_LT(maxAbsBetween(r, r.heading_err, 90, 120), 1.0);
  EXPECT_LT(maxAbsBetween(r, r.tilt_err, 20, 120), 1.0);
  EXPECT_LT(nh / n, 2.0);
  EXPECT_LT(nt / n, 2.0);
}

// The gains are time constants in seconds: a heading offset decays alike at 50, 100 and 400 Hz.
TEST(Ahrs, TheResponseDoesNotDependOnTheSampleRate) {
  std::vector<double> err_at_4s;
  for (double hz : {50.0, 100.0, 400.0}) {
    Motion mo;
    mo.imu_hz = hz;
    mo.mag_hz = hz / 4;
    mo.gyro_noise = mo.accel_noise = mo.mag_noise = 0;
    fn::AhrsConfig c;
    c.field_reference_uT = 50;
    c.inclination_reference_rad = 65 * kDeg;
    c.mag_rejection_rad = 30 * kDeg;  // let a 20 deg step in
    fn::Ahrs ahrs(c);
    // At 10 s the magnetic north seems to turn by 20 deg (a declination step the gyro cannot
    // see, magnitude and inclination unchanged): the heading follows with the heading time
    // constant.
    mo.field_n = [](double t) {
      return t < 10 ? kField : Vec3(fn::Rz(-20 * kDeg).transpose() * kField);
    };
    const SimRun r = simulate(mo, ahrs, 14);
    double e = 0;
    for (std::size_t i = 0; i < r.t.size(); ++i)
      if (r.t[i] <= 14) e = r.heading_err[i];
    err_at_4s.push_back(e);
  }
  // 20 deg * exp(-4 s / 4 s) = 7.4 deg from the new north, at every rate.
  for (double e : err_at_4s)
    EXPECT_NEAR(std::abs(std::abs(e) - 20), 7.4, 1.0) << e;
  EXPECT_NEAR(err_at_4s[0], err_at_4s[2], 0.5);
}

// A magnetic disturbance (a nearby magnet: +30 % magnitude and a field turned by 90 deg) for 30 s
// while the body turns: the heading is held on the gyros and comes back after; the heading
// variance grows during the hold.
TEST(Ahrs, HoldsTheHeadingThroughAMagneticDisturbance) {
  Motion mo;
  mo.rate = [](double t) { return Vec3(0, 0, 0.2 * std::sin(0.2 * t)); };
  mo.field_n = [](double t) {
    return t >= 20 && t < 50 ? Vec3(1.3 * (fn::Rz(90 * kDeg).transpose() * kField)) : kField;
  };
  fn::Ahrs ahrs;
  const SimRun r = simulate(mo, ahrs, 70);
  const auto disturbed =
      std::count(r.mag_events.begin(), r.mag_events.end(), fn::AhrsEvent::kFieldDisturbed);
  EXPECT_GT(disturbed, 700);  // 30 s at 25 Hz
  EXPECT_LT(maxAbsBetween(r, r.heading_err, 20, 50), 1.5);
  EXPECT_LT(maxAbsBetween(r, r.heading_err, 55, 70), 1.0);
  double var_before = 0, var_end = 0;
  for (std::size_t i = 0; i < r.t.size(); ++i) {
    if (r.t[i] < 20) var_before = r.heading_var[i];
    if (r.t[i] < 50) var_end = r.heading_var[i];
  }
  EXPECT_GT(var_end, 4 * var_before);
}

// A clean field (magnitude and inclination right) that keeps disagreeing with the gyro heading
// by more than mag_rejection_rad: after mag_recovery_s the heading is reset to it.
TEST(Ahrs, RecoversFromAGyroHeadingThatDriftedAway) {
  Motion mo;
  mo.field_n = [](double t) {
    return t < 15 ? kField : Vec3(fn::Rz(-40 * kDeg).transpose() * kField);
  };
  fn::Ahrs ahrs;
  const SimRun r = simulate(mo, ahrs, 30);
  const auto innovation =
      std::count(r.mag_events.begin(), r.mag_events.end(), fn::AhrsEvent::kMagInnovation);
  const auto recovered =
      std::count(r.mag_events.begin(), r.mag_events.end(), fn::AhrsEvent::kMagRecovered);
  EXPECT_GT(innovation, 100);  // about 5 s at 25 Hz
  EXPECT_EQ(recovered, 1);
  EXPECT_NEAR(std::abs(r.heading_err.back()), 40, 0.5);  // follows the new north
}

// A sustained 3.35 m/s^2 horizontal acceleration for 10 s: |f| changes by only 0.55 m/s^2 (inside
// the magnitude tolerance), the angle test holds the tilt on the gyros, and no recovery takes
// the tilted specific force for gravity.
TEST(Ahrs, RejectsSustainedAcceleration) {
  Motion mo;
  mo.accel_n = [](double t) { return t >= 20 && t < 30 ? Vec3(3, 1.5, 0) : Vec3::Zero(); };
  fn::Ahrs ahrs;
  const SimRun r = simulate(mo, ahrs, 40);
  EXPECT_LT(maxAbsBetween(r, r.tilt_err, 20, 40), 0.3);
}

// A tilt that drifted while the accelerometer was refused (a 4-s shake, |f| far from g, with a
// 6 deg/s rate error the bias does not explain) is recovered once the body is calm, after
// accel_recovery_s of rejections.
TEST(Ahrs, RecoversATiltThatDriftedDuringAShake) {
  Motion mo;
  mo.accel_n = [](double t) {
    return t >= 20 && t < 24 ? Vec3(0, 0, 6 * std::sin(40 * t)) : Vec3::Zero();
  };
  mo.rate_error = [](double t) { return t >= 20 && t < 24 ? Vec3(0.1, 0, 0) : Vec3::Zero(); };
  fn::Ahrs ahrs;
  const SimRun r = simulate(mo, ahrs, 40);
  EXPECT_GT(maxAbsBetween(r, r.tilt_err, 23, 24.5), 15);  // drifted by 23 deg
  // Recovered within 2 s of the end of accel_recovery_s (measured: at 26.x s, to 0.06 deg).
  EXPECT_LT(maxAbsBetween(r, r.tilt_err, 28, 40), 0.5);
}

// 6-axis mode: no magnetometer, the heading is the gyros' from initial_heading_rad, and its
// variance grows without bound.
TEST(Ahrs, SixAxisModeHoldsTheHeadingOnTheGyros) {
  Motion mo;
  mo.rate = tumble;
  mo.q0 = fn::quaternionFromEuler({30 * kDeg, 0, 0});
  fn::AhrsConfig c;
  c.use_magnetometer = false;
  c.initial_heading_rad = 30 * kDeg;
  fn::Ahrs ahrs(c);
  const SimRun r = simulate(mo, ahrs, 60);
  EXPECT_TRUE(std::all_of(r.mag_events.begin(), r.mag_events.end(),
                          [](fn::AhrsEvent e) { return e == fn::AhrsEvent::kMagIgnored; }));
  EXPECT_LT(maxAbsBetween(r, r.heading_err, 0, 60), 2.0);
  EXPECT_GT(r.heading_var.back(), r.heading_var[r.heading_var.size() / 2]);
}

// Non-finite samples are refused and change nothing.
// The gyro integration alone (every accelerometer sample refused by its magnitude): the attitude
// stays a unit quaternion to rounding, sample after sample, and follows a constant rate's exact
// rotation, both for steps under 0.03 rad (normalized by a series, no square root) and above.
TEST(Ahrs, TheGyroIntegrationStaysUnitAndFollowsTheExactRotation) {
  for (const double rate : {0.5, 4.0}) {  // rad/s: steps of 0.005 and 0.04 rad at 100 Hz
    fn::AhrsConfig c;
    c.use_magnetometer = false;
    fn::Ahrs ahrs(c);
    ahrs.updateImu(0, Vec3::Zero(), Vec3(0, 0, -kG));  // the tilt: level
    const Quat q0 = ahrs.state().q_nb;
    const Vec3 w = rate * Vec3(0.6, -0.48, 0.64);  // |w| = rate
    double worst_norm = 0;
    const int n = 100'000;  // 1000 s
    for (int k = 1; k <= n; ++k) {
      ASSERT_EQ(ahrs.updateImu(k * 10'000'000LL, w, Vec3(0, 0, -2 * kG)),
                fn::AhrsEvent::kAccelMagnitude);
      worst_norm = std::max(worst_norm, std::abs(ahrs.state().q_nb.norm() - 1));
    }
    const double angle = rate * n * 0.01;
    const Quat exact = q0 * Quat(Eigen::AngleAxisd(angle, w.normalized()));
    const double err = ahrs.state().q_nb.angularDistance(exact);
    std::printf(
        "gyro integration at %.1f rad/s: |q| - 1 at most %.1e, after %.0f rad of turn "
        "%.2e rad off the exact rotation\n",
        rate, worst_norm, angle, err);
    EXPECT_LT(worst_norm, 1e-14);
    // The steps are exp(v) to third order: about 2e-10 rad of error per 0.04-rad step.
    EXPECT_LT(err, rate < 1 ? 1e-8 : 1e-4);
  }
}

TEST(Ahrs, RefusesNonFiniteSamples) {
  fn::Ahrs ahrs;
  for (int k = 0; k < 50; ++k)
    ahrs.updateImu(k * 10'000'000, Vec3::Zero(), Vec3(0, 0, -kG));
  ahrs.updateMag(500'000'000, kField);
  const Quat q = ahrs.state().q_nb;
  EXPECT_EQ(ahrs.updateImu(510'000'000, Vec3(NAN, 0, 0), Vec3(0, 0, -kG)),
            fn::AhrsEvent::kNonFinite);
  EXPECT_EQ(ahrs.updateImu(520'000'000, Vec3::Zero(), Vec3(0, INFINITY, -kG)),
            fn::AhrsEvent::kNonFinite);
  EXPECT_EQ(ahrs.updateMag(530'000'000, Vec3(0, 0, NAN)), fn::AhrsEvent::kNonFinite);
  EXPECT_TRUE(ahrs.state().q_nb.isApprox(q));
  EXPECT_TRUE(ahrs.state().q_nb.coeffs().allFinite());
}

// x-io's recording (tests/data/fusion_ahrs_xio) against x-io Fusion's AHRS output. Criteria
// (the issue's): outside 95-135 s and after 5 s, heading within 5 deg of Fusion's >= 95 % of the
// time; during 100-135 s (a magnetic disturbance at about 101-115 s, which pulls Fusion's own
// output off after its 5-s rejection timeout) no excursion over 10 deg from the gyro-held heading
// (our attitude and bias at 100 s, propagated by the raw gyro alone).
TEST(Ahrs, BeatsTheDisturbanceOnTheXioRecording) {
  auto read = [](const std::string& path) {
    std::ifstream f(path);
    std::string line;
    std::getline(f, line);
    std::vector<std::vector<double>> rows;
    while (std::getline(f, line)) {
      std::stringstream ss(line);
      std::string cell;
      std::vector<double> v;
      while (std::getline(ss, cell, ','))
        v.push_back(std::stod(cell));
      rows.push_back(v);
    }
    return rows;
  };
  const std::string dir = std::string(FUSION_TEST_DATA_DIR) + "/fusion_ahrs_xio/";
  const auto data = read(dir + "sensor_data.csv");
  const auto ref = read(dir + "fusion_reference_output.csv");
  ASSERT_EQ(data.size(), ref.size());
  fn::Ahrs ahrs;
  Vec3 last_m(NAN, NAN, NAN);
  std::vector<double> dh;
  double sr = 0, sp = 0, hold_max = 0, t_prev = 0, nees_tilt = 0, nees_heading = 0;
  Quat held;
  Vec3 held_bias;
  bool holding = false;
  int disturbed = 0;
  for (std::size_t i = 0; i < data.size(); ++i) {
    const auto& r = data[i];
    const double t = r[0];
    // Sensor frame: x forward, z up (NWU) -> FRD: y and z negated; gyro deg/s, accel g, mag uT.
    const Vec3 w(r[1] * kDeg, -r[2] * kDeg, -r[3] * kDeg);
    const Vec3 f(r[4] * kG, -r[5] * kG, -r[6] * kG);
    const Vec3 m(r[7], -r[8], -r[9]);
    ahrs.updateImu(std::llround(t * 1e9), w, f);
    if (m != last_m) {  // the magnetometer's own updates (it repeats between them)
      disturbed += ahrs.updateMag(std::llround(t * 1e9), m) == fn::AhrsEvent::kFieldDisturbed;
      last_m = m;
    }
    if (holding) held = fn::integrateQuaternion(held, w - held_bias, t - t_prev);
    t_prev = t;
    if (!holding && t >= 100) {
      holding = true;
      held = ahrs.state().q_nb;
      held_bias = ahrs.state().gyro_bias_radps;
    }
    const auto e = ahrs.euler();
    if (holding && t <= 135)
      hold_max = std::max(hold_max, std::abs(headingErrorDeg(ahrs.state().q_nb, held)));
    if (t >= 5 && (t < 95 || t > 135)) {
      // Fusion: NWU Earth frame, z-up sensor -> our roll = roll, pitch = -pitch, heading = -yaw.
      dh.push_back(std::abs(std::remainder(e.yaw / kDeg + ref[i][3], 360.0)));
      sr += std::pow(e.roll / kDeg - ref[i][1], 2);
      sp += std::pow(e.pitch / kDeg + ref[i][2], 2);
      // The published sigmas against Fusion's attitude (itself not the truth: conservative).
      const double er = std::remainder(e.roll / kDeg - ref[i][1], 360.0) * kDeg;
      const double ep = (e.pitch / kDeg + ref[i][2]) * kDeg;
      nees_tilt += (er * er + ep * ep) / (2 * ahrs.state().tilt_variance_rad2);
      nees_heading += std::pow(dh.back() * kDeg, 2) / ahrs.state().heading_variance_rad2;
    }
  }
  const double n = static_cast<double>(dh.size());
  const double within5 =
      static_cast<double>(std::count_if(dh.begin(), dh.end(), [](double x) { return x < 5; })) / n;
  std::sort(dh.begin(), dh.end());
  std::printf(
      "ahrs vs x-io Fusion outside 95-135 s: heading within 5 deg %.1f %%, median %.2f deg, p95 "
      "%.2f deg; roll RMS %.2f deg, pitch RMS %.2f deg; 100-135 s: max %.2f deg from the "
      "gyro-held heading; %d magnetometer samples disturbed\n",
      100 * within5, dh[dh.size() / 2], dh[dh.size() * 95 / 100], std::sqrt(sr / n),
      std::sqrt(sp / n), hold_max, disturbed);
  EXPECT_GE(within5, 0.95);
  EXPECT_LT(hold_max, 10);
  EXPECT_GT(disturbed, 100);
  std::printf("ahrs sigmas against Fusion: NEES tilt %.2f, heading %.2f\n", nees_tilt / n,
              nees_heading / n);
  EXPECT_LT(nees_tilt / n, 2.0);  // 51.8 with the white-noise model alone
  EXPECT_LT(nees_heading / n, 2.0);
}

// A hand-held motion: the tumble with the linear accelerations of a moving hand (0.3-0.6 m/s^2
// at 0.2-0.5 Hz). The accelerometer then sees more than gravity, correlated over seconds, and the
// tilt error follows it; a variance from the white-noise model alone said 0.1 deg where the error
// was 0.5 (tilt NEES 14.8 on a motion-capture recording). The published variance covers it, in
// 9-axis and in 6-axis mode (no magnetometer).
TEST(Ahrs, LinearAccelerationsOfAHandHeldMotionAreCoveredByTheTiltVariance) {
  for (double slow : {1.0, 0.3})  // periods of 2-5 s, and of 7-16 s
    for (bool mag : {true, false}) {
      Motion mo;
      mo.rate = tumble;
      mo.accel_n = [slow](double t) {
        return Vec3(0.6 * std::sin(2.1 * slow * t), 0.5 * std::cos(1.3 * slow * t + 0.4),
                    0.3 * std::sin(3.0 * slow * t));
      };
      mo.gyro_bias = Vec3(0.3, 0.2, -0.4) * kDeg;
      fn::AhrsConfig c;
      c.use_magnetometer = mag;
      fn::Ahrs ahrs(c);
      const SimRun r = simulate(mo, ahrs, 120);
      const auto [nh, nt] = neesAfter(r, 20);
      std::printf("hand-held (%s, x%.1f): tilt max %.2f deg, NEES heading %.2f, tilt %.2f\n",
                  mag ? "9-axis" : "6-axis", slow, maxAbsBetween(r, r.tilt_err, 20, 120), nh, nt);
      EXPECT_LT(nt, 2.0) << (mag ? "9-axis" : "6-axis");
      if (mag) {
        EXPECT_LT(nh, 2.0);
      }
    }
}
