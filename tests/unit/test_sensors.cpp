// core/sensors: error models followed by calibration are the identity; the ADC conversion, the
// temperature offset and the noise processes match their closed forms.
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include <Eigen/LU>

#include "fusion/sensors/error_model.hpp"

using namespace fusion::sensors;

namespace {
constexpr double kDeg = M_PI / 180.0;

// The seed lecture's estimated rate-gyro parameters (its calibration table).
TriadErrors seedGyro() {
  TriadErrors e;
  e.d_xy = 0.53 * kDeg;
  e.d_xz = 0.018 * kDeg;
  e.d_yx = 0.29 * kDeg;
  e.d_yz = -0.60 * kDeg;
  e.d_zx = 0.32 * kDeg;
  e.d_zy = 0.84 * kDeg;
  e.scale_factor_error = Vec3(-1.22e-2, -6.77e-3, -7.55e-3);
  e.bias = Vec3(-0.51, -9.2e-3, -1.25e-2) * kDeg;  // rad/s
  return e;
}
}  // namespace

TEST(TriadCalibration, SeedTableBuildsS) {
  const Mat3 S = seedGyro().S();
  EXPECT_DOUBLE_EQ(S(0, 0), 1 - 1.22e-2);
  EXPECT_DOUBLE_EQ(S(0, 1), 0.53 * kDeg);
  EXPECT_DOUBLE_EQ(S(2, 1), 0.84 * kDeg);
  EXPECT_DOUBLE_EQ(S(1, 2), -0.60 * kDeg);
}

TEST(TriadCalibration, ErrorModelThenCalibrationIsTheIdentity) {
  std::mt19937_64 rng(9);
  std::uniform_real_distribution<double> u(-3, 3);
  const TriadCalibration cal(seedGyro());
  for (int i = 0; i < 1000; ++i) {
    const Vec3 w(u(rng), u(rng), u(rng));
    const Vec3 raw = cal.corrupt(w);
    EXPECT_LT((cal.calibrate(raw) - w).norm(), 1e-14);
  }
  // The error model is S^-1 (w + beta), computed here independently by a solve; an uncalibrated
  // reading is visibly off (scale error 1.2 % and bias 0.51 deg/s partly cancel on this axis).
  const Vec3 w(1, 0, 0);
  const Vec3 expected = seedGyro().S().fullPivLu().solve(w + seedGyro().bias);
  EXPECT_LT((cal.corrupt(w) - expected).norm(), 1e-15);
  EXPECT_GT((cal.corrupt(w) - w).norm(), 5e-3);
  EXPECT_THROW(TriadCalibration().configure(Mat3::Zero(), Vec3::Zero()), ConfigError);
  Mat3 nan = Mat3::Identity();
  nan(0, 0) = NAN;
  EXPECT_THROW(TriadCalibration().configure(nan, Vec3::Zero()), ConfigError);
}

TEST(DigitalLevelConverter, SeedFormulaQuantizationAndSaturation) {
  // A 12-bit unipolar ADC, V_ref 3.3 V, gain 2, gyro 0.67 mV/(deg/s) around a 1.65 V null.
  DigitalLevelConverter::Config c;
  c.bits = 12;
  c.v_ref = 3.3;
  c.gain = 2.0;
  c.scale_factor = 0.67e-3 / kDeg;  // V per rad/s
  c.offset = {1.65, 0.0, 25.0};
  const DigitalLevelConverter adc(c);
  EXPECT_DOUBLE_EQ(adc.lsb(), 3.3 / 4096);
  EXPECT_EQ(adc.minLevel(), 0);
  EXPECT_EQ(adc.maxLevel(), 4095);
  // x = [(DL * LSB) - offset] / (A * SF)
  EXPECT_DOUBLE_EQ(adc.toPhysical(2048, 25.0), (2048 * 3.3 / 4096 - 1.65) / (2.0 * c.scale_factor));
  // Round trip within half an LSB of the physical unit.
  const double half_lsb = 0.5 * adc.lsb() / (c.gain * c.scale_factor);
  std::mt19937_64 rng(1);
  std::uniform_real_distribution<double> u(-0.9, 0.9);  // rad/s, inside the range
  double worst = 0;
  for (int i = 0; i < 10000; ++i) {
    const double x = u(rng);
    const auto d = adc.toLevel(x, 25.0);
    ASSERT_FALSE(d.saturated);
    worst = std::max(worst, std::abs(adc.toPhysical(d.level, 25.0) - x));
  }
  EXPECT_LE(worst, half_lsb * (1 + 1e-12));
  EXPECT_GT(worst, 0.9 * half_lsb);  // quantization is really there
  // Saturation at both ends, flagged.
  EXPECT_EQ(adc.toLevel(100.0, 25.0).level, 4095);
  EXPECT_TRUE(adc.toLevel(100.0, 25.0).saturated);
  EXPECT_EQ(adc.toLevel(-100.0, 25.0).level, 0);
  EXPECT_TRUE(adc.toLevel(NAN, 25.0).saturated);
  // Bipolar range.
  c.bipolar = true;
  c.bits = 16;
  const DigitalLevelConverter bi(c);
  EXPECT_EQ(bi.minLevel(), -32768);
  EXPECT_EQ(bi.maxLevel(), 32767);
}

TEST(DigitalLevelConverter, TemperatureCompensatedOffset) {
  // O(T) = O0 + a_T dT: with the coefficient known, the output does not depend on T.
  DigitalLevelConverter::Config c;
  c.bits = 24;
  c.v_ref = 5.0;
  c.offset = {2.5, 1.2e-3, 25.0};  // 1.2 mV per degC
  const DigitalLevelConverter adc(c);
  EXPECT_DOUBLE_EQ(c.offset.at(35.0), 2.5 + 1.2e-2);
  for (double T : {-20.0, 0.0, 25.0, 60.0}) {
    const auto d = adc.toLevel(0.3, T);
    EXPECT_NEAR(adc.toPhysical(d.level, T), 0.3, adc.lsb());
  }
  // Ignoring the temperature shifts the reading by a_T dT / (A SF).
  const auto hot = adc.toLevel(0.3, 65.0);
  EXPECT_NEAR(adc.toPhysical(hot.level, 25.0) - 0.3, 1.2e-3 * 40.0, 2 * adc.lsb());
}

TEST(DigitalLevelConverter, BadConfigurationIsRefused) {
  DigitalLevelConverter::Config c;
  c.bits = 0;
  EXPECT_THROW(DigitalLevelConverter{c}, ConfigError);
  c.bits = 33;
  EXPECT_THROW(DigitalLevelConverter{c}, ConfigError);
  c.bits = 12;
  c.v_ref = 0;
  EXPECT_THROW(DigitalLevelConverter{c}, ConfigError);
  c.v_ref = 3.3;
  c.scale_factor = 0;
  EXPECT_THROW(DigitalLevelConverter{c}, ConfigError);
  c.scale_factor = 1;
  c.gain = NAN;
  EXPECT_THROW(DigitalLevelConverter{c}, ConfigError);
}

TEST(AxisNoise, WhiteNoiseRandomWalkAndInstabilityMatchTheirParameters) {
  std::mt19937_64 rng(42);
  const double dt = 0.01;  // 100 Hz
  // White noise density N: per-sample sigma N / sqrt(dt).
  {
    AxisNoise n({0.01, 0, 0, 100});
    double s2 = 0;
    const int k = 200000;
    for (int i = 0; i < k; ++i)
      s2 += std::pow(n.sample(dt, rng), 2);
    EXPECT_NEAR(std::sqrt(s2 / k), 0.01 / std::sqrt(dt), 0.01 * 0.1 / std::sqrt(dt) * 0.3);
  }
  // Random walk density K: bias variance K^2 T after T seconds (over many runs).
  {
    const double K = 1e-3, T = 10.0;
    double v = 0;
    const int runs = 2000;
    for (int r = 0; r < runs; ++r) {
      AxisNoise n({0, K, 0, 100});
      for (int i = 0; i < static_cast<int>(T / dt); ++i)
        n.sample(dt, rng);
      v += n.bias() * n.bias() / runs;
    }
    EXPECT_NEAR(v, K * K * T, 0.1 * K * K * T);
  }
  // Gauss-Markov bias instability: stationary sigma, started at 0.
  {
    AxisNoise n({0, 0, 0.005, 1.0});
    double s2 = 0;
    int m = 0;
    for (int i = 0; i < 400000; ++i) {
      n.sample(dt, rng);
      if (i > 1000) {
        s2 += n.bias() * n.bias();
        ++m;
      }
    }
    EXPECT_NEAR(std::sqrt(s2 / m), 0.005, 0.005 * 0.1);
  }
  EXPECT_THROW(AxisNoise({-1, 0, 0, 1}), ConfigError);
  EXPECT_THROW(AxisNoise({0, 0, 0, 0}), ConfigError);
}
