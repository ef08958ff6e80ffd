// nav::MagneticDisturbance and nav::AidingMonitor, the aiding checks of the filters. The one
// magnetic disturbance test of the ins_filter, the compass and the AHRS: absolute bounds, a given
// or learnt reference, and the magnitude and inclination tolerances about it.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <random>
#include <vector>

#include "fusion/nav/aiding_checks.hpp"
#include "fusion/nav/imu_noise_check.hpp"
#include "fusion/nav/magnetic_disturbance.hpp"

namespace {

using fusion::nav::MagneticDisturbance;
using fusion::nav::MagneticDisturbanceConfig;
using fusion::nav::MagneticVerdict;
constexpr double kDeg = M_PI / 180;

MagneticDisturbanceConfig filterLike() {  // the ins_filter's defaults
  MagneticDisturbanceConfig c;
  c.min_field = 20;
  c.max_field = 80;
  c.magnitude_tolerance_fraction = 0.05;
  c.inclination_tolerance_rad = 3 * kDeg;
  c.learn_samples = 50;
  return c;
}

// The test from the field's down and horizontal components (no arc tangent once the reference is
// known) gives the verdict of the angle test, for any field and reference, the bounds past +-90 deg
// included; while learning it learns the same reference.
TEST(MagneticDisturbance, TheComponentTestAgreesWithTheAngleTest) {
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> u(-1, 1);
  int disturbed = 0, clean = 0;
  for (const double ref_deg : {64.0, -64.0, 0.0, 88.0, -89.5, 89.9}) {
    for (const double tol_deg : {3.0, 5.0, 30.0}) {
      MagneticDisturbanceConfig c = filterLike();
      c.inclination_tolerance_rad = tol_deg * kDeg;
      if (tol_deg == 30) c.magnitude_tolerance_fraction = std::numeric_limits<double>::infinity();
      MagneticDisturbance by_angle(c), by_components(c);
      by_angle.setReference(48, ref_deg * kDeg);
      by_components.setReference(48, ref_deg * kDeg);
      for (int k = 0; k < 2000; ++k) {
        const double down = 60 * u(rng), horizontal = 60 * std::abs(u(rng)) * (k % 50 ? 1 : 0);
        // Mostly the reference's magnitude, so that the inclination decides.
        const double field = k % 7 ? 48.0 : std::hypot(down, horizontal);
        const double incl = std::atan2(down, horizontal);
        // Not within rounding of a bound, where either answer is right.
        if (std::abs(std::abs(incl - ref_deg * kDeg) - tol_deg * kDeg) < 1e-9) continue;
        const MagneticVerdict a = by_angle.test(k, field, incl);
        ASSERT_EQ(by_components.test(k, field, down, horizontal), a)
            << "down " << down << " horizontal " << horizontal << " reference " << ref_deg
            << " deg, tolerance " << tol_deg << " deg";
        (a == MagneticVerdict::kDisturbed ? disturbed : clean)++;
      }
    }
  }
  EXPECT_GT(disturbed, 1000);  // both verdicts well represented
  EXPECT_GT(clean, 1000);
  MagneticDisturbance learn_a(filterLike()), learn_c(filterLike());
  for (int k = 0; k < 50; ++k) {
    const double down = 43 + 0.1 * (k % 3), horizontal = 21 - 0.1 * (k % 2);
    EXPECT_EQ(learn_c.test(k, 48, down, horizontal), MagneticVerdict::kLearning);
    learn_a.test(k, 48, std::atan2(down, horizontal));
  }
  ASSERT_TRUE(learn_c.hasReference());
  EXPECT_EQ(learn_c.referenceInclinationRad(), learn_a.referenceInclinationRad());
}

TEST(MagneticDisturbance, BoundsAreInclusiveAndAbsolute) {
  const MagneticDisturbance d(filterLike());
  EXPECT_TRUE(d.inBounds(20));
  EXPECT_TRUE(d.inBounds(80));
  EXPECT_FALSE(d.inBounds(19.999));
  EXPECT_FALSE(d.inBounds(80.001));
  EXPECT_FALSE(d.inBounds(std::numeric_limits<double>::quiet_NaN()));
}

TEST(MagneticDisturbance, TheReferenceIsTheMeanOfTheFirstSamplesThenTolerancesApply) {
  MagneticDisturbance d(filterLike());
  for (int k = 0; k < 49; ++k) {
    EXPECT_EQ(d.test(k, 48.0 + (k % 2 ? 1 : -1), (64.0 + (k % 2 ? 0.5 : -0.5)) * kDeg),
              MagneticVerdict::kLearning);
    EXPECT_FALSE(d.hasReference());
  }
  EXPECT_EQ(d.test(49, 49.0, 64.5 * kDeg), MagneticVerdict::kLearning);  // the 50th completes it
  ASSERT_TRUE(d.hasReference());
  EXPECT_NEAR(d.referenceField(), 48.0, 1e-12);  // 25 at 47, 25 at 49
  EXPECT_NEAR(d.referenceInclinationRad(), 64.0 * kDeg, 1e-12);
  EXPECT_EQ(d.test(50, 48.0 * 1.049, 64 * kDeg), MagneticVerdict::kClean);
  EXPECT_EQ(d.test(51, 48.0 * 1.051, 64 * kDeg), MagneticVerdict::kDisturbed);
  EXPECT_EQ(d.test(52, 48.0 * 0.949, 64 * kDeg), MagneticVerdict::kDisturbed);
  EXPECT_EQ(d.test(53, 48.0, 66.9 * kDeg), MagneticVerdict::kClean);
  EXPECT_EQ(d.test(54, 48.0, 67.1 * kDeg), MagneticVerdict::kDisturbed);
  EXPECT_EQ(d.test(55, 48.0, 60.9 * kDeg), MagneticVerdict::kDisturbed);
  d.reset();
  EXPECT_FALSE(d.hasReference());
  EXPECT_EQ(d.test(56, 30, 0), MagneticVerdict::kLearning);
}

TEST(MagneticDisturbance, LearntOverADurationLikeTheAhrs) {
  MagneticDisturbanceConfig c;
  c.magnitude_tolerance_fraction = 0.10;
  c.inclination_tolerance_rad = 5 * kDeg;
  c.learn_samples = 0;
  c.learn_duration_s = 2.0;
  MagneticDisturbance d(c);
  const int64_t t0 = 7'000'000'123;
  for (int k = 0; k < 40; ++k) {  // 20 Hz: 1.95 s after the first
    EXPECT_EQ(d.test(t0 + k * 50'000'000LL, 50.0, 60 * kDeg), MagneticVerdict::kLearning);
    EXPECT_FALSE(d.hasReference()) << k;
  }
  EXPECT_EQ(d.test(t0 + 2'000'000'000LL, 51.0, 61 * kDeg), MagneticVerdict::kLearning);
  ASSERT_TRUE(d.hasReference());
  EXPECT_NEAR(d.referenceField(), (40 * 50.0 + 51.0) / 41, 1e-12);
  EXPECT_EQ(d.test(t0 + 2'050'000'000LL, 56.0, 60 * kDeg), MagneticVerdict::kDisturbed);
}

TEST(MagneticDisturbance, AGivenInclinationWithoutAMagnitudeTestLikeTheCompass) {
  MagneticDisturbanceConfig c;
  c.learn_samples = 0;
  c.inclination_tolerance_rad = 90 * kDeg;  // the compass's default: no check in effect
  MagneticDisturbance d(c);
  d.setReference(0, 0);
  for (double field : {1.0, 48.0, 1e4})
    for (double incl : {-89.0, 0.0, 89.0})
      EXPECT_EQ(d.test(0, field, incl * kDeg), MagneticVerdict::kClean) << field << " " << incl;
  MagneticDisturbanceConfig narrow = c;
  narrow.inclination_tolerance_rad = 5 * kDeg;
  MagneticDisturbance e(narrow);
  e.setReference(0, 60 * kDeg);
  EXPECT_EQ(e.test(0, 1e4, 64 * kDeg), MagneticVerdict::kClean);
  EXPECT_EQ(e.test(0, 1e4, 66 * kDeg), MagneticVerdict::kDisturbed);
}

// The learnt reference is the mean of the learning samples, whatever their order, and so are the
// verdicts after it.
TEST(MagneticDisturbance, TheLearntReferenceAndTheVerdictsDoNotDependOnTheLearningOrder) {
  std::mt19937 rng(7);
  std::normal_distribution<double> field(48, 1.5), incl(64 * kDeg, 1 * kDeg);
  std::vector<std::pair<double, double>> learning;
  for (int k = 0; k < 50; ++k)
    learning.emplace_back(field(rng), incl(rng));
  std::vector<std::pair<double, double>> after;
  for (int k = 0; k < 200; ++k)
    after.emplace_back(48 * (1 + 0.2 * (k / 200.0 - 0.5)), (64 + 10 * (k / 200.0 - 0.5)) * kDeg);
  MagneticDisturbance first(filterLike());
  for (const auto& [f, i] : learning)
    first.test(0, f, i);
  std::vector<MagneticVerdict> want;
  for (const auto& [f, i] : after)
    want.push_back(first.test(0, f, i));
  EXPECT_GT(std::count(want.begin(), want.end(), MagneticVerdict::kDisturbed), 20);
  EXPECT_GT(std::count(want.begin(), want.end(), MagneticVerdict::kClean), 20);
  for (int trial = 0; trial < 20; ++trial) {
    std::shuffle(learning.begin(), learning.end(), rng);
    MagneticDisturbance d(filterLike());
    for (const auto& [f, i] : learning)
      d.test(0, f, i);
    EXPECT_NEAR(d.referenceField(), first.referenceField(), 1e-12);
    EXPECT_NEAR(d.referenceInclinationRad(), first.referenceInclinationRad(), 1e-14);
    for (std::size_t k = 0; k < after.size(); ++k) {
      // A sample within rounding of a tolerance may fall either side; none of these does.
      EXPECT_EQ(d.test(0, after[k].first, after[k].second), want[k]) << k;
    }
  }
}

}  // namespace

namespace {

using fusion::nav::AidingMonitor;
using fusion::nav::FrozenFixCheck;

// nav::FrozenFixCheck: the same position bit for bit while the filter moves is frozen; the same
// position at rest, or a position that moved by one ulp, is not.
TEST(FrozenFixCheck, TheSamePositionWhileMovingIsFrozen) {
  FrozenFixCheck f(0.5);
  EXPECT_FALSE(f.frozen(47.1, 8.2, 400.0, 10.0)) << "the first fix has no previous one";
  EXPECT_TRUE(f.frozen(47.1, 8.2, 400.0, 10.0));
  EXPECT_FALSE(f.frozen(47.1, 8.2, 400.0, 0.4)) << "at rest the same fix is expected";
  EXPECT_FALSE(f.frozen(47.1, std::nextafter(8.2, 9.0), 400.0, 10.0));
  EXPECT_TRUE(f.frozen(47.1, std::nextafter(8.2, 9.0), 400.0, 0.51));
  EXPECT_FALSE(f.frozen(47.1, 8.2, 400.5, 10.0));
}

// nav::AidingMonitor, the ins_filter's silent-aiding check: silent once after more than the
// timeout without an accepted update, on the data clock, and back at the next one.
TEST(AidingMonitor, SilentOnceAfterTheTimeoutAndBackAtTheNextAcceptedUpdate) {
  AidingMonitor m(2'000'000'000);
  EXPECT_EQ(m.lastHeardNs(), -1);
  EXPECT_FALSE(m.check(10'000'000'000));  // the clock starts at the first check
  EXPECT_EQ(m.lastHeardNs(), 10'000'000'000);
  EXPECT_FALSE(m.check(12'000'000'000));  // exactly the timeout: not yet
  EXPECT_TRUE(m.check(12'000'000'001));
  EXPECT_TRUE(m.silent());
  EXPECT_FALSE(m.check(20'000'000'000)) << "said once";
  EXPECT_EQ(m.lastHeardNs(), 10'000'000'000);
  EXPECT_TRUE(m.heard(21'000'000'000)) << "back";
  EXPECT_FALSE(m.silent());
  EXPECT_FALSE(m.heard(21'500'000'000));
  EXPECT_FALSE(m.check(23'500'000'000));
  EXPECT_TRUE(m.check(23'600'000'000));
}

}  // namespace
