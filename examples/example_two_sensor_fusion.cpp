// The seed's two-sensor data fusion: z1 = x + v1, z2 = x + v2, and the optimal linear
// combination x^ = s2^2/(s1^2+s2^2) z1 + s1^2/(s1^2+s2^2) z2, with its limit cases, then a
// Monte-Carlo check that the fused variance is what the formula says.
#include <cmath>

#include <cstdio>
#include <random>
#include "example_check.hpp"

#include "fusion/estimation/estimate_fusion.hpp"

using namespace fusion::estimation;

int main() {
  fusion::examples::Checks check;
  std::printf("Two-sensor fusion (seed lecture)\n");
  std::printf("  %-28s %8s %8s %8s %8s | %10s %10s %8s\n", "case", "z1", "s1", "z2", "s2",
              "x_fused", "s_fused", "k1");
  struct Case {
    const char* name;
    double z1, s1, z2, s2;
  } cases[] = {{"sensor 1 worse", 10.0, 2.0, 12.0, 1.0},
               {"sigma1 = sigma2: average", 10.0, 1.0, 12.0, 1.0},
               {"sigma1 = 0: exact sensor 1", 10.0, 0.0, 12.0, 1.0},
               {"sigma2 = 0: exact sensor 2", 10.0, 3.0, 12.0, 0.0}};
  for (const auto& c : cases) {
    const ScalarFusion f = fuseTwo(c.z1, c.s1 * c.s1, c.z2, c.s2 * c.s2);
    std::printf("  %-28s %8.3f %8.3f %8.3f %8.3f | %10.4f %10.4f %8.4f  [%s]\n", c.name, c.z1, c.s1,
                c.z2, c.s2, f.estimate.value, std::sqrt(f.estimate.variance), f.weights[0],
                toString(f.status));
    check(ok(f.status) && std::isfinite(f.estimate.value), "finite result for every limit case");
  }
  check(fuseTwo(10, 1, 12, 1).estimate.value == 11.0, "equal sigmas average");
  check(fuseTwo(10, 0, 12, 1).estimate.value == 10.0, "an exact sensor wins");
  const ScalarFusion bad = fuseTwo(10, 0, 12, 0);
  std::printf("  two exact sensors that disagree -> %s\n", toString(bad.status));
  check(bad.status == Status::kInconsistent, "contradicting exact sensors are reported");

  // Monte-Carlo: the fused estimate's spread equals the predicted sigma.
  std::mt19937_64 rng(1);
  std::normal_distribution<double> g(0, 1);
  const double x = 5.0, s1 = 2.0, s2 = 1.0;
  double sum2 = 0;
  const int n = 200000;
  for (int i = 0; i < n; ++i) {
    const ScalarFusion f = fuseTwo(x + s1 * g(rng), s1 * s1, x + s2 * g(rng), s2 * s2);
    sum2 += std::pow(f.estimate.value - x, 2);
  }
  const double predicted = std::sqrt(s1 * s1 * s2 * s2 / (s1 * s1 + s2 * s2));
  const double measured = std::sqrt(sum2 / n);
  std::printf(
      "  Monte-Carlo (%d trials): fused sigma predicted %.4f, measured %.4f "
      "(best single sensor %.4f)\n",
      n, predicted, measured, s2);
  check(std::abs(measured / predicted - 1.0) < 0.01, "Monte-Carlo sigma within 1 %");
  return check.finish();
}
