#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "fusion/estimation/digital_filters.hpp"

using namespace fusion::estimation;

TEST(MovingAverage, SeedThreeTapExample) {
  MovingAverage ma({3});
  const double x[] = {3, 6, 9, 12, 0};
  const double expected[] = {3, 4.5, 6, 9, 7};
  for (int i = 0; i < 5; ++i) {
    ASSERT_EQ(ma.update(x[i]), Status::kOk);
    EXPECT_DOUBLE_EQ(ma.value(), expected[i]);
  }
  EXPECT_EQ(ma.update(NAN), Status::kNonFinite);
  EXPECT_DOUBLE_EQ(ma.value(), 7);
  EXPECT_THROW(MovingAverage({0}), ConfigError);
}

TEST(MovingAverage, NoDriftOverManySamples) {
  MovingAverage ma({7});
  for (int i = 0; i < 1000000; ++i)
    ma.update(1e6 + 0.1 * (i % 7));
  EXPECT_NEAR(ma.value(), 1e6 + 0.3, 1e-9);
}

TEST(LowPass, SeedRecursionAndStepResponse) {
  LowPassFilter lp({0.2});
  lp.update(0.0);
  for (int n = 1; n <= 10; ++n) {
    lp.update(1.0);
    EXPECT_NEAR(lp.value(), 1.0 - std::pow(0.8, n), 1e-15);
  }
  const auto c = LowPassFilter::fromCutoff(1.0, 0.01);
  EXPECT_NEAR(c.a, 0.01 / (1.0 / (2 * M_PI) + 0.01), 1e-15);
  EXPECT_THROW(LowPassFilter({0.0}), ConfigError);
  EXPECT_THROW(LowPassFilter({1.5}), ConfigError);
  EXPECT_THROW(LowPassFilter::fromCutoff(-1, 0.01), ConfigError);
}

TEST(AlphaFilter, PredictCorrectAndPredictOnly) {
  AlphaFilter f({0.25});
  f.initialize(0.0);
  ASSERT_EQ(f.predictWithRate(2.0, 0.5), Status::kOk);  // x- = 1
  ASSERT_EQ(f.correct(3.0), Status::kOk);               // x^ = 0.75*1 + 0.25*3
  EXPECT_DOUBLE_EQ(f.value(), 1.5);
  ASSERT_EQ(f.predictWithRate(2.0, 0.5), Status::kOk);  // no measurement: prediction only
  EXPECT_DOUBLE_EQ(f.value(), 2.5);
  EXPECT_EQ(f.correct(NAN), Status::kNonFinite);
  EXPECT_EQ(f.predictWithRate(1.0, -1.0), Status::kOutOfOrder);
  EXPECT_DOUBLE_EQ(f.value(), 2.5);
  EXPECT_THROW(AlphaFilter({-0.1}), ConfigError);
}

TEST(ComplementaryFilter, RemovesBothNoisesOnAConstant) {
  // z1 = x + slow drift (low-frequency noise), z2 = x + white noise (high-frequency noise).
  std::mt19937_64 rng(1);
  std::normal_distribution<double> g(0, 1);
  ComplementaryFilter cf({0.02});
  const double x = 5.0;
  double drift = 0, err2 = 0, raw1 = 0, raw2 = 0;
  const int n = 20000;
  for (int i = 0; i < n; ++i) {
    drift = 0.9999 * drift + 0.01 * g(rng);
    const double z1 = x + drift, z2 = x + 0.5 * g(rng);
    ASSERT_EQ(cf.update(z1, z2), Status::kOk);
    if (i > 2000) {
      err2 += std::pow(cf.value() - x, 2);
      raw1 += drift * drift;
      raw2 += std::pow(z2 - x, 2);
    }
  }
  EXPECT_LT(err2, 0.5 * raw1);
  EXPECT_LT(err2, 0.5 * raw2);
}

TEST(ComplementaryFilter, EqualsHighPassPlusLowPass) {
  // x^ = HP(z1) + LP(z2) with HP = 1 - LP, checked against explicit LP filters.
  ComplementaryFilter cf({0.1});
  LowPassFilter lp1({0.1}), lp2({0.1});
  for (int i = 0; i < 100; ++i) {
    const double z1 = std::sin(0.3 * i), z2 = std::cos(0.05 * i);
    cf.update(z1, z2);
    lp1.update(z1);
    lp2.update(z2);
    EXPECT_NEAR(cf.value(), (z1 - lp1.value()) + lp2.value(), 1e-12);
  }
}

TEST(TiltComplementaryFilter, SeedFormula) {
  TiltComplementaryFilter f({0.98});
  ASSERT_EQ(f.update(0.0, 0.1, 0.01), Status::kOk);  // initializes from the accelerometer
  EXPECT_DOUBLE_EQ(f.value(), 0.1);
  ASSERT_EQ(f.update(1.0, 0.2, 0.01), Status::kOk);
  EXPECT_NEAR(f.value(), 0.98 * (0.1 + 1.0 * 0.01) + 0.02 * 0.2, 1e-15);
  EXPECT_EQ(f.update(NAN, 0.2, 0.01), Status::kNonFinite);
  EXPECT_EQ(f.update(0, 0.2, -0.01), Status::kOutOfOrder);
  EXPECT_NEAR(TiltComplementaryFilter::fromTimeConstant(0.49, 0.01).alpha, 0.98, 1e-12);
  EXPECT_THROW(TiltComplementaryFilter({1.2}), ConfigError);
}

TEST(TiltComplementaryFilter, RejectsGyroBiasAndAccelerometerNoise) {
  // A true tilt oscillation; the gyro has a constant bias, the accelerometer white noise.
  std::mt19937_64 rng(2);
  std::normal_distribution<double> g(0, 1);
  const double dt = 0.01, bias = 0.05;
  TiltComplementaryFilter f({0.98});
  double gyro_only = 0, err_cf = 0, err_acc = 0, max_gyro_err = 0;
  for (int k = 0; k < 10000; ++k) {
    const double t = k * dt, theta = 0.3 * std::sin(0.5 * t), omega = 0.15 * std::cos(0.5 * t);
    const double acc = theta + 0.05 * g(rng);
    f.update(omega + bias, acc, dt);
    gyro_only += (omega + bias) * dt;
    if (k > 500) {
      err_cf += std::pow(f.value() - theta, 2);
      err_acc += std::pow(acc - theta, 2);
      max_gyro_err = std::max(max_gyro_err, std::abs(gyro_only - theta));
    }
  }
  EXPECT_LT(err_cf, 0.5 * err_acc);
  EXPECT_GT(max_gyro_err, 1.0);  // integrating the biased gyro alone drifts away
}
