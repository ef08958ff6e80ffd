// nav::MotionHistory: the propagated velocity change over a span, interpolated between stamps
// off any grid, bounded by its window, corrections not included (only what add() was given).
#include <gtest/gtest.h>

#include "fusion/nav/motion_history.hpp"

using fusion::nav::MotionHistory;
using fusion::nav::Vec3;

TEST(MotionHistory, TheChangeOverASpanIsTheIntegralOfWhatWasAdded) {
  MotionHistory h(500'000'000);
  // a constant acceleration of (1, -2, 0.5) m/s^2, steps of 9.7 ms from an odd start
  int64_t t = 1'000'000'003;
  h.add(t, Vec3::Zero());
  for (int i = 0; i < 200; ++i) {
    t += 9'700'000;
    h.add(t, Vec3(1, -2, 0.5) * 0.0097);
  }
  const auto d = h.velocityChange(t - 125'000'000, t);
  ASSERT_TRUE(d.has_value());
  EXPECT_NEAR((*d - Vec3(1, -2, 0.5) * 0.125).norm(), 0, 1e-12);
  // the window is kept, older is gone
  EXPECT_TRUE(h.velocityChange(t - 500'000'000, t).has_value());
  EXPECT_FALSE(h.velocityChange(t - 600'000'000, t).has_value());
  EXPECT_FALSE(h.velocityChange(t - 1000, t + 1000).has_value()) << "the future is unknown";
  EXPECT_FALSE(h.velocityChange(t, t - 1000).has_value());
  h.clear();
  EXPECT_FALSE(h.velocityChange(t, t).has_value());
}

TEST(MotionHistory, AnEqualStampAddsToTheLastEntry) {
  MotionHistory h(1'000'000'000);
  h.add(0, Vec3::Zero());
  h.add(10, Vec3(1, 0, 0));
  h.add(10, Vec3(1, 0, 0));  // the state reached 10 again: two propagations ending there
  const auto d = h.velocityChange(0, 10);
  ASSERT_TRUE(d.has_value());
  EXPECT_DOUBLE_EQ(d->x(), 2);
  const auto half = h.velocityChange(5, 10);
  ASSERT_TRUE(half.has_value());
  EXPECT_DOUBLE_EQ(half->x(), 1);
}
