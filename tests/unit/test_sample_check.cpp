// The sample check every sensor sample passes at the synchronizer (core/sensors/sample_check).
#include "fusion/sensors/sample_check.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <random>

namespace fusion::sensors {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
constexpr double kInf = std::numeric_limits<double>::infinity();

Cov3 diag(double a, double b, double c) {
  return {a, 0, 0, 0, b, 0, 0, 0, c};
}

TEST(SampleCheck, AGoodImuSamplePasses) {
  const SampleLimits lim;
  const auto v = checkImu({0.01, -0.02, 0.3}, {0.1, 0.2, -9.81}, diag(1e-6, 1e-6, 1e-6),
                          diag(1e-4, 1e-4, 1e-4), kNaN, lim);
  EXPECT_TRUE(v.ok()) << v.field;
}

TEST(SampleCheck, EachImuFaultHasItsReasonAndField) {
  const SampleLimits lim;
  const Cov3 c = diag(1e-6, 1e-6, 1e-6);
  auto v = checkImu({kNaN, 0, 0}, {0, 0, -9.8}, c, c, 20, lim);
  EXPECT_EQ(v.fault, SampleFault::kNotFinite);
  EXPECT_EQ(v.field, "angular_rate_radps");
  v = checkImu({0, 0, 0}, {0, -kInf, -9.8}, c, c, 20, lim);
  EXPECT_EQ(v.fault, SampleFault::kNotFinite);
  EXPECT_EQ(v.field, "specific_force_mps2");
  // The reported case: one finite but absurd line, gyro 1e10 rad/s.
  v = checkImu({1e10, 0, 0}, {0, 0, -9.8}, c, c, 20, lim);
  EXPECT_EQ(v.fault, SampleFault::kOutOfRange);
  EXPECT_EQ(v.field, "angular_rate_radps");
  v = checkImu({0, 0, 0}, {0, 0, -2001}, c, c, 20, lim);
  EXPECT_EQ(v.fault, SampleFault::kOutOfRange);
  v = checkImu({0, 0, 0}, {0, 0, -9.8}, c, c, 1e6, lim);
  EXPECT_EQ(v.fault, SampleFault::kOutOfRange);
  EXPECT_EQ(v.field, "temperature_c");
  v = checkImu({0, 0, 0}, {0, 0, -9.8}, c, c, kInf, lim);
  EXPECT_EQ(v.fault, SampleFault::kNotFinite);
  v = checkImu({0, 0, 0}, {0, 0, -9.8}, diag(-1e-6, 1, 1), c, 20, lim);
  EXPECT_EQ(v.fault, SampleFault::kBadCovariance);
  EXPECT_EQ(v.field, "angular_rate_covariance");
  // The limits are the caller's: a 4000 deg/s gyro passes a 100 rad/s limit, not a 50 one.
  SampleLimits tight = lim;
  tight.max_rate_radps = 50;
  EXPECT_TRUE(checkImu({70, 0, 0}, {0, 0, -9.8}, c, c, 20, lim).ok());
  EXPECT_EQ(checkImu({70, 0, 0}, {0, 0, -9.8}, c, c, 20, tight).fault, SampleFault::kOutOfRange);
}

TEST(SampleCheck, CovarianceMustBeSymmetricPositiveSemiDefiniteAndFinite) {
  EXPECT_TRUE(checkCovariance("c", diag(1, 2, 3)).ok());
  EXPECT_TRUE(checkCovariance("c", diag(0, 0, 0)).ok());  // an ideal (simulated) sensor
  EXPECT_TRUE(checkCovariance("c", {4, 2, 0, 2, 4, 0, 0, 0, 1}).ok());
  // Correlation 1: semi-definite, allowed.
  EXPECT_TRUE(checkCovariance("c", {1, 1, 0, 1, 1, 0, 0, 0, 1}).ok());
  // Correlation above 1: indefinite although every variance is positive.
  EXPECT_EQ(checkCovariance("c", {1, 2, 0, 2, 1, 0, 0, 0, 1}).fault, SampleFault::kBadCovariance);
  EXPECT_EQ(checkCovariance("c", {1, 0.5, 0, 0.1, 1, 0, 0, 0, 1}).fault,
            SampleFault::kBadCovariance);  // not symmetric
  EXPECT_EQ(checkCovariance("c", {1, 0, 0, 0, 1, 0, 0, 0, kNaN}).fault, SampleFault::kNotFinite);
  EXPECT_EQ(checkCovariance("c", diag(1e300, 1, 1)).fault, SampleFault::kBadCovariance);
  // Scale-free: the same shape is judged alike in any unit.
  EXPECT_TRUE(checkCovariance("c", {4e-12, 2e-12, 0, 2e-12, 4e-12, 0, 0, 0, 1e-12}).ok());
  EXPECT_EQ(checkCovariance("c", {1e-12, 2e-12, 0, 2e-12, 1e-12, 0, 0, 0, 1e-12}).fault,
            SampleFault::kBadCovariance);
}

TEST(SampleCheck, RandomCovariancesAreJudgedByTheirEigenvalues) {
  // Property: A A^T is always accepted; A A^T - (lambda_min + d) I with d > 0 never is.
  std::mt19937 rng(7);
  std::normal_distribution<double> n(0, 1);
  std::uniform_real_distribution<double> scale_exp(-10, 10);
  for (int k = 0; k < 2000; ++k) {
    double a[9];
    for (double& x : a)
      x = n(rng);
    const double s = std::pow(10.0, scale_exp(rng));
    Cov3 c{};
    for (int i = 0; i < 3; ++i)
      for (int j = 0; j < 3; ++j) {
        double sum = 0;
        for (int l = 0; l < 3; ++l)
          sum += a[3 * i + l] * a[3 * j + l];
        c[static_cast<std::size_t>(3 * i + j)] = s * sum;
      }
    ASSERT_TRUE(checkCovariance("c", c).ok()) << k;
    // Shifted down by its trace: the smallest eigenvalue is then negative for sure.
    const double tr = c[0] + c[4] + c[8];
    Cov3 bad = c;
    bad[0] -= 0.5 * tr;
    bad[4] -= 0.5 * tr;
    bad[8] -= 0.5 * tr;
    // Its diagonal may stay positive; its smallest eigenvalue is lambda_min - tr/2 < 0.
    ASSERT_EQ(checkCovariance("c", bad).fault, SampleFault::kBadCovariance) << k;
  }
}

TEST(SampleCheck, GnssFix) {
  const SampleLimits lim;
  const Cov3 p = diag(4, 4, 9), v = diag(0.01, 0.01, 0.04);
  EXPECT_TRUE(checkGnssFix(48.1, 11.5, 520, {1, 2, 0}, p, v, lim).ok());
  // Velocity not measured: NaN with NaN covariance.
  const Cov3 nan_cov{kNaN, kNaN, kNaN, kNaN, kNaN, kNaN, kNaN, kNaN, kNaN};
  EXPECT_TRUE(checkGnssFix(48.1, 11.5, 520, {kNaN, kNaN, kNaN}, p, nan_cov, lim).ok());
  EXPECT_EQ(checkGnssFix(91, 11.5, 520, {1, 2, 0}, p, v, lim).field, "lat_deg");
  EXPECT_EQ(checkGnssFix(48, -181, 520, {1, 2, 0}, p, v, lim).field, "lon_deg");
  EXPECT_EQ(checkGnssFix(48, 11, 2e5, {1, 2, 0}, p, v, lim).field, "alt_m");
  EXPECT_EQ(checkGnssFix(48, 11, 520, {3000, 0, 0}, p, v, lim).field, "velocity_ned_mps");
  EXPECT_EQ(checkGnssFix(48, 11, 520, {1, kNaN, 0}, p, v, lim).fault, SampleFault::kNotFinite);
  EXPECT_EQ(checkGnssFix(48, 11, 520, {1, 2, 0}, diag(-1, 4, 9), v, lim).field,
            "position_covariance_ned");
  EXPECT_EQ(checkGnssFix(kNaN, 11, 520, {1, 2, 0}, p, v, lim).fault, SampleFault::kNotFinite);
}

TEST(SampleCheck, MagAndRawSatellites) {
  const SampleLimits lim;
  EXPECT_TRUE(checkMag({20, 1, 45}, diag(0.1, 0.1, 0.1), lim).ok());
  EXPECT_EQ(checkMag({2e4, 1, 45}, diag(0.1, 0.1, 0.1), lim).fault, SampleFault::kOutOfRange);
  RawSatelliteValues s{2.2e7, 9, -300, 0.01, {1.5e7, 1e7, 2e7}, {1000, -2000, 500}, 1e4};
  EXPECT_TRUE(checkRawSatellite(s).ok());
  RawSatelliteValues r = s;
  r.pseudorange_m = kNaN;  // no pseudorange: skipped by the filter, not a fault
  r.position_ecef_m[0] = kInf;
  EXPECT_TRUE(checkRawSatellite(r).ok());
  r = s;
  r.pseudorange_variance_m2 = -1;
  EXPECT_EQ(checkRawSatellite(r).field, "pseudorange_variance_m2");
  r = s;
  r.position_ecef_m[2] = 1e12;
  EXPECT_EQ(checkRawSatellite(r).fault, SampleFault::kOutOfRange);
  r = s;
  r.range_rate_mps = kNaN;  // no Doppler
  r.range_rate_variance_m2ps2 = kNaN;
  EXPECT_TRUE(checkRawSatellite(r).ok());
  EXPECT_STREQ(toString(SampleFault::kBadCovariance), "bad_covariance");
}

}  // namespace
}  // namespace fusion::sensors
