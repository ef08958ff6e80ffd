// Calibration round trips on simulated data with known parameters (the seed's rate-gyro table as
// one truth): every parameter recovered within its reported 3 sigma; bad manoeuvres refused with
// a reason. Allan variance: simulated white noise and Gauss-Markov bias recovered within 10 %.
#include <gtest/gtest.h>

#include <Eigen/LU>
#include <cmath>
#include <random>

#include "fusion/sensors/allan.hpp"
#include "fusion/sensors/calibration.hpp"

namespace fsn = fusion::sensors;
using fsn::Mat3;
using fsn::Vec3;
using fusion::estimation::Status;

namespace {

constexpr double kDeg = M_PI / 180;

// The seed's estimated rate-gyro parameters (lecture, "3D rate gyro calibration").
fsn::TriadErrors seedGyro() {
  fsn::TriadErrors e;
  e.d_xy = 0.53 * kDeg;
  e.d_xz = 0.018 * kDeg;
  e.d_yx = 0.29 * kDeg;
  e.d_yz = -0.60 * kDeg;
  e.d_zx = 0.32 * kDeg;
  e.d_zy = 0.84 * kDeg;
  e.scale_factor_error = Vec3(-1.22e-2, -6.77e-3, -7.55e-3);
  e.bias = Vec3(-0.51, -9.2e-3, -1.25e-2) * kDeg;
  return e;
}

void expectWithin3Sigma(const fsn::TriadFit& f, const fsn::TriadErrors& truth) {
  const Mat3 S = truth.S();
  for (int i = 0; i < 3; ++i) {
    for (int j = 0; j < 3; ++j) {
      EXPECT_GT(f.S_std(i, j), 0);
      EXPECT_NEAR(f.S(i, j), S(i, j), 3 * f.S_std(i, j)) << "S(" << i << "," << j << ")";
    }
    EXPECT_NEAR(f.bias[i], truth.bias[i], 3 * f.bias_std[i]) << "bias " << i;
  }
}

}  // namespace

TEST(Calibration, RateTableRecoversTheSeedsGyroParametersWithinThreeSigma) {
  const fsn::TriadErrors truth = seedGyro();
  const fsn::TriadCalibration cal(truth);
  std::mt19937_64 rng(11);
  std::normal_distribution<double> noise(0, 0.02 * kDeg);
  fsn::TriadSamples in;
  // Rate-table plateaus: +-30, +-90 deg/s about each axis, 200 samples each, and at rest.
  for (int axis = 0; axis < 3; ++axis)
    for (double rate : {-90.0, -30.0, 0.0, 30.0, 90.0})
      for (int k = 0; k < 200; ++k) {
        Vec3 w = Vec3::Zero();
        w[axis] = rate * kDeg;
        in.truth.push_back(w);
        in.raw.push_back(cal.corrupt(w) + Vec3(noise(rng), noise(rng), noise(rng)));
      }
  fsn::TriadFit f;
  std::string why;
  ASSERT_EQ(fsn::fitTriad(in, false, 25, &f, &why), Status::kOk) << why;
  expectWithin3Sigma(f, truth);
  const auto e = f.errors();
  EXPECT_NEAR(e.d_xy / kDeg, 0.53, 0.01);
  EXPECT_NEAR(e.scale_factor_error.x(), -1.22e-2, 1e-4);
  EXPECT_NEAR(f.residual_rms.x() / kDeg, 0.02, 0.002) << "residuals = the noise";
}

TEST(Calibration, TemperatureSweepRecoversTheOffsetCoefficient) {
  fsn::TriadErrors truth = seedGyro();
  const fsn::TriadCalibration cal(truth);
  const Vec3 aT = Vec3(0.002, -0.001, 0.0005) * kDeg;  // deg/s per degC
  std::mt19937_64 rng(5);
  std::normal_distribution<double> noise(0, 0.02 * kDeg);
  fsn::TriadSamples in;
  for (int axis = 0; axis < 3; ++axis)
    for (double rate : {-60.0, 0.0, 60.0})
      for (int k = 0; k < 300; ++k) {
        const double T = 10 + 30.0 * k / 300;  // a sweep from 10 to 40 degC on every plateau
        Vec3 w = Vec3::Zero();
        w[axis] = rate * kDeg;
        in.truth.push_back(w);
        in.temperature_c.push_back(T);
        in.raw.push_back(cal.corrupt(w + aT * (T - 25)) + Vec3(noise(rng), noise(rng), noise(rng)));
      }
  fsn::TriadFit f;
  std::string why;
  ASSERT_EQ(fsn::fitTriad(in, true, 25, &f, &why), Status::kOk) << why;
  expectWithin3Sigma(f, truth);
  for (int i = 0; i < 3; ++i)
    EXPECT_NEAR(f.temperature_coefficient[i], aT[i], 3 * f.temperature_coefficient_std[i]) << i;
}

TEST(Calibration, SixPositionTestRecoversAccelerometerBiasScaleAndMisalignment) {
  fsn::TriadErrors truth;
  truth.scale_factor_error = Vec3(2e-3, -1.5e-3, 1e-3);
  truth.d_xy = 1e-3;
  truth.d_xz = -2e-3;
  truth.d_yx = 0.5e-3;
  truth.d_yz = 1.5e-3;
  truth.d_zx = -1e-3;
  truth.d_zy = 0.8e-3;
  truth.bias = Vec3(0.05, -0.03, 0.08);
  const fsn::TriadCalibration cal(truth);
  std::mt19937_64 rng(3);
  std::normal_distribution<double> noise(0, 0.005);
  fsn::TriadSamples in;
  const double g = 9.80665;
  for (int axis = 0; axis < 3; ++axis)
    for (double sign : {-1.0, 1.0})
      for (int k = 0; k < 500; ++k) {
        Vec3 f = Vec3::Zero();
        f[axis] = -sign * g;  // specific force: up is -g along the axis that points down
        in.truth.push_back(f);
        in.raw.push_back(cal.corrupt(f) + Vec3(noise(rng), noise(rng), noise(rng)));
      }
  fsn::TriadFit f;
  std::string why;
  ASSERT_EQ(fsn::fitTriad(in, false, 25, &f, &why), Status::kOk) << why;
  expectWithin3Sigma(f, truth);
}

TEST(Calibration, RefusesAManoeuvreThatDoesNotExciteAnAxisOrIsTooShort) {
  fsn::TriadSamples in;
  for (int k = 0; k < 100; ++k) {
    in.truth.push_back(Vec3((k % 2 ? 1 : -1) * 1.0, (k % 3 ? 1 : -1) * 0.5, 0.0));  // z never
    in.raw.push_back(in.truth.back());
  }
  fsn::TriadFit f;
  std::string why;
  EXPECT_EQ(fsn::fitTriad(in, false, 25, &f, &why), Status::kRankDeficient);
  EXPECT_NE(why.find("does not excite the z axis"), std::string::npos) << why;
  in.truth.resize(5);
  in.raw.resize(5);
  EXPECT_EQ(fsn::fitTriad(in, false, 25, &f, &why), Status::kDimensionMismatch);
  EXPECT_NE(why.find("too short"), std::string::npos) << why;
  in = {};
  for (int k = 0; k < 100; ++k) {
    in.truth.push_back(Vec3(k % 3 == 0, k % 3 == 1, k % 3 == 2) * (k % 2 ? 1.0 : -1.0));
    in.raw.push_back(in.truth.back());
    in.temperature_c.push_back(25.0);
  }
  EXPECT_EQ(fsn::fitTriad(in, true, 25, &f, &why), Status::kRankDeficient);
  EXPECT_NE(why.find("temperature"), std::string::npos) << why;
}

TEST(Calibration, EllipsoidFitRecoversHardAndSoftIronWithinThreeSigma) {
  Mat3 S;  // symmetric soft iron
  S << 1.05, 0.03, -0.02, 0.03, 0.97, 0.04, -0.02, 0.04, 1.02;
  const Vec3 beta(12.0, -8.0, 5.0);
  const Mat3 Sinv = S.inverse();
  const double B = 48.0;
  std::mt19937_64 rng(9);
  std::normal_distribution<double> noise(0, 0.3);
  std::uniform_real_distribution<double> u(-1, 1);
  std::vector<Vec3> m;
  for (int k = 0; k < 2000; ++k) {
    Vec3 d(u(rng), u(rng), u(rng));
    if (d.norm() < 0.1) continue;
    m.push_back(Sinv * (B * d.normalized() + beta) + Vec3(noise(rng), noise(rng), noise(rng)));
  }
  fsn::EllipsoidFit f;
  std::string why;
  ASSERT_EQ(fsn::fitEllipsoid(m, B, &f, &why), Status::kOk) << why;
  for (int i = 0; i < 3; ++i) {
    for (int j = 0; j < 3; ++j)
      EXPECT_NEAR(f.S(i, j), S(i, j), 3 * f.S_std(i, j)) << i << j;
    EXPECT_NEAR(f.bias[i], beta[i], 3 * f.bias_std[i]) << i;
  }
  EXPECT_LT(f.residual_rms, 0.6);
  // Turned only about z (a car on level ground): the fit is refused, with the reason.
  std::vector<Vec3> flat;
  for (int k = 0; k < 500; ++k) {
    const double a = 2 * M_PI * k / 500;
    flat.push_back(Sinv * (Vec3(20 * std::cos(a), 20 * std::sin(a), 43) + beta));
  }
  EXPECT_EQ(fsn::fitEllipsoid(flat, B, &f, &why), Status::kRankDeficient);
  EXPECT_NE(why.find("rotate the sensor about every axis"), std::string::npos) << why;
}

TEST(Allan, RecoversWhiteNoiseAndGaussMarkovBiasWithinTenPercent) {
  fsn::AxisNoise::Config c;
  c.white_density = 0.005 * kDeg;      // rad/s/sqrt(Hz)
  c.instability_sigma = 0.002 * kDeg;  // rad/s
  c.instability_tau_s = 20;
  fsn::AxisNoise axis(c);
  std::mt19937_64 rng(2);
  const double dt = 0.01;
  std::vector<double> x(720000);  // 2 h at 100 Hz
  for (auto& v : x)
    v = axis.sample(dt, rng);
  const auto a = fsn::allanDeviation(x, dt);
  ASSERT_GT(a.size(), 30u);
  // White noise alone: sigma(tau) = N / sqrt(tau) at short tau.
  EXPECT_NEAR(a.front().adev * std::sqrt(a.front().tau_s), c.white_density, 0.05 * c.white_density);
  fsn::NoiseParameters p;
  std::string why;
  ASSERT_EQ(fsn::fitNoise(a, &p, &why), Status::kOk) << why;
  EXPECT_NEAR(p.white_density, c.white_density, 0.1 * c.white_density);
  EXPECT_NEAR(p.instability_sigma, c.instability_sigma, 0.1 * c.instability_sigma);
  // The correlation time is weakly determined (the bump is flat): seeds 2, 7, 13 gave 20.0,
  // 26.7, 23.8 s; N and sigma stayed within 0.3 % and 7 %.
  EXPECT_NEAR(p.instability_tau_s, c.instability_tau_s, 0.5 * c.instability_tau_s);
  std::printf("Allan: N %.4g (true %.4g), GM sigma %.4g (true %.4g), tau %.1f s (true %.0f)\n",
              p.white_density, c.white_density, p.instability_sigma, c.instability_sigma,
              p.instability_tau_s, c.instability_tau_s);
  EXPECT_EQ(fsn::fitNoise({a.begin(), a.begin() + 5}, &p, &why), Status::kDimensionMismatch);
}
