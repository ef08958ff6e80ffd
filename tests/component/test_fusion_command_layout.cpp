// FusionCommand, the master's reset of its locals, has one layout written and read in one place
// (components/common/nav_state.hpp): what the master packs is what a local unpacks, and a command
// of any other shape is refused with what is wrong, never applied.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "../../components/common/nav_state.hpp"
#include "fusion/nav/wgs84.hpp"

namespace {

using fusion::components::fillFusionReset;
using fusion::components::fillNoReset;
using fusion::components::kResetStateSize;
using fusion::components::readFusionReset;
using fusion::nav::InsEkf;
using fusion::nav::NavEstimate;

NavEstimate anEstimate() {
  NavEstimate f;
  f.t_ns = 123'456'789'012;
  f.s.pos = fusion::nav::wgs84::fromDegrees(47.3977, 8.5456, 488.25);
  f.s.v_n = fusion::nav::Vec3(3.25, -1.5, 0.125);
  f.s.q_nb = fusion::nav::Quat(0.9, 0.1, -0.2, 0.3).normalized();
  f.bg = fusion::nav::Vec3(1e-4, -2e-4, 3e-5);
  f.ba = fusion::nav::Vec3(0.01, -0.02, 0.03);
  for (int r = 0; r < InsEkf::N; ++r)
    for (int c = 0; c < InsEkf::N; ++c)
      f.P(r, c) = r == c ? 0.1 * (r + 1) : 1e-3 * (r + c) / (1 + std::abs(r - c));
  return f;
}

TEST(FusionCommandLayout, WhatTheMasterPacksALocalUnpacks) {
  const NavEstimate f = anEstimate();
  fusion::msg::FusionCommand c;
  fillFusionReset(c, f.t_ns, 7, f);
  EXPECT_EQ(c.mode(), 1);
  EXPECT_EQ(c.state_dim(), static_cast<uint32_t>(InsEkf::N));
  EXPECT_EQ(c.state().size(), kResetStateSize);
  EXPECT_EQ(c.covariance().size(), static_cast<std::size_t>(InsEkf::N * InsEkf::N));
  EXPECT_EQ(c.reset_counter(), 7u);
  NavEstimate g;
  ASSERT_EQ(readFusionReset(c, &g), "");
  EXPECT_EQ(g.t_ns, f.t_ns);
  EXPECT_NEAR(g.s.pos.lat_rad, f.s.pos.lat_rad, 1e-15);
  EXPECT_NEAR(g.s.pos.lon_rad, f.s.pos.lon_rad, 1e-15);
  EXPECT_DOUBLE_EQ(g.s.pos.h_m, f.s.pos.h_m);
  EXPECT_EQ(g.s.v_n, f.s.v_n);
  EXPECT_NEAR((g.s.q_nb.coeffs() - f.s.q_nb.coeffs()).norm(), 0.0, 1e-15);
  EXPECT_EQ(g.bg, f.bg);
  EXPECT_EQ(g.ba, f.ba);
  EXPECT_EQ(g.P, f.P);  // row-major both ways: an asymmetric P would show a transpose
}

TEST(FusionCommandLayout, ACommandOfAnotherShapeIsRefusedWithWhatIsWrong) {
  const NavEstimate f = anEstimate();
  fusion::msg::FusionCommand good;
  fillFusionReset(good, f.t_ns, 1, f);
  NavEstimate g;
  auto refused = [&](fusion::msg::FusionCommand c) { return readFusionReset(c, &g); };

  fusion::msg::FusionCommand c = good;
  c.state_dim(16);  // the length of `state`, not the error-state dimension
  EXPECT_NE(refused(c).find("state_dim 16"), std::string::npos) << refused(c);
  c = good;
  c.state().pop_back();
  EXPECT_NE(refused(c).find("15 state values, not 16"), std::string::npos) << refused(c);
  c = good;
  c.covariance().resize(16 * 16, 0.0);
  EXPECT_NE(refused(c).find("256 covariance values, not 15x15"), std::string::npos) << refused(c);
  c = good;
  c.state()[4] = std::numeric_limits<double>::quiet_NaN();
  EXPECT_NE(refused(c).find("state value is not finite"), std::string::npos) << refused(c);
  c = good;
  c.covariance()[17] = std::numeric_limits<double>::infinity();
  EXPECT_NE(refused(c).find("covariance value is not finite"), std::string::npos) << refused(c);
  c = good;
  c.state()[6] *= 1.01;  // the quaternion w
  EXPECT_NE(refused(c).find("not a unit one"), std::string::npos) << refused(c);

  fusion::msg::FusionCommand none;
  fillNoReset(none, f.t_ns, 3);
  EXPECT_EQ(none.mode(), 0);
  EXPECT_EQ(none.state_dim(), 0u);
  EXPECT_TRUE(none.state().empty());
  EXPECT_TRUE(none.covariance().empty());
  EXPECT_EQ(none.header().stamp_ns(), f.t_ns);
  EXPECT_NE(refused(none).find("mode 0 is not a reset"), std::string::npos) << refused(none);
}

}  // namespace
