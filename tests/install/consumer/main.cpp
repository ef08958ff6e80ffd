#include <cmath>
#include <cstdio>

#include "fusion/estimation/estimate_fusion.hpp"
#include "fusion/estimation/kalman.hpp"
#include "fusion/nav/compass.hpp"

int main() {
  using namespace fusion;
  const auto f = estimation::fuseTwo(10.0, 4.0, 12.0, 1.0);
  estimation::KalmanFilter<2> kf;  // header-only template, instantiated here
  kf.initialize(estimation::Vec<2>::Zero(), estimation::Mat<2, 2>::Identity());
  kf.update<1>(estimation::Vec<1>(1.0), estimation::Mat<1, 2>(1, 0), estimation::Mat<1, 1>(1.0));
  nav::CompassSolution c;
  const auto s = nav::tiltCompensatedHeading(nav::Vec3(0, 0, -9.8), nav::Vec3(20, 0, 40), 0, c);
  std::printf("fused %.3f, kf %.3f, heading %.3f\n", f.estimate.value, kf.x()(0), c.heading_rad);
  const bool ok = std::abs(f.estimate.value - 11.6) < 1e-12 && std::abs(kf.x()(0) - 0.5) < 1e-12 &&
                  s == estimation::Status::kOk && std::abs(c.heading_rad) < 1e-12;
  return ok ? 0 : 1;
}
