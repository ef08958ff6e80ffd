// The seed's 1D gyro calibration z(w) = a w + b on a rate table, solved three ways: batch least
// squares, recursive least squares, and a Kalman filter with Phi = I, Q = 0 (the seed's
// "perfect model; no process noise"). All three must agree on a and b.
#include <cmath>

#include <cstdio>
#include <random>
#include "example_check.hpp"

#include "fusion/estimation/kalman.hpp"
#include "fusion/estimation/least_squares.hpp"
#include "fusion/estimation/rls.hpp"

using namespace fusion::estimation;

int main() {
  const double a_true = 0.025;  // V per deg/s (nominal scale factor)
  const double b_true = 2.5;    // V (null offset)
  const double sigma = 0.005;   // V, output noise
  std::mt19937_64 rng(2015);
  std::normal_distribution<double> g(0, 1);
  // Rate table: -100..100 deg/s in 10 deg/s steps, 5 samples each.
  std::vector<double> rates, volts;
  for (int r = -100; r <= 100; r += 10)
    for (int k = 0; k < 5; ++k) {
      rates.push_back(r);
      volts.push_back(a_true * r + b_true + sigma * g(rng));
    }
  const int n = static_cast<int>(rates.size());
  MatX H(n, 2);
  VecX z(n);
  for (int i = 0; i < n; ++i) {
    H(i, 0) = rates[i];
    H(i, 1) = 1.0;
    z(i) = volts[i];
  }
  const MatX R = MatX::Identity(n, n) * sigma * sigma;

  // 1) batch (weighted) least squares
  const LeastSquaresResult batch = solveWeightedLeastSquares(H, z, R);
  if (!ok(batch.status)) {
    std::printf("batch least squares failed: %s\n", toString(batch.status));
    return 1;
  }
  // 2) recursive least squares, started from the batch solution of the first two rate steps
  //    (one rate step alone cannot separate a from b: that start is rank deficient)
  const int n0 = 10;
  RecursiveLeastSquares rls;
  Status s = rls.initializeFromBatch(H.topRows(n0), z.head(n0), R.topLeftCorner(n0, n0));
  for (int i = n0; i < n && ok(s); ++i)
    s = rls.update(H.row(i), z.segment(i, 1), MatX::Constant(1, 1, sigma * sigma));
  if (!ok(s)) {
    std::printf("recursive least squares failed: %s\n", toString(s));
    return 1;
  }
  // 3) Kalman filter on the constant parameters, with a vague prior
  KalmanFilter<2> kf;
  // Prior sigma 100 on a and b: vague next to the data, yet not so large that the first update
  // loses the digits of P to cancellation.
  kf.initialize(Vec<2>::Zero(), Mat<2, 2>::Identity() * 1e4);
  for (int i = 0; i < n; ++i) {
    kf.predict(Mat<2, 2>::Identity(), Mat<2, 2>::Zero());
    kf.update<1>(Vec<1>(z(i)), Mat<1, 2>(rates[i], 1.0), Mat<1, 1>(sigma * sigma));
  }

  std::printf("Gyro line fit z = a w + b (%d rate-table samples, sigma %.3f V)\n", n, sigma);
  std::printf("  %-22s %14s %12s %14s %12s\n", "method", "a [V/(deg/s)]", "sigma_a", "b [V]",
              "sigma_b");
  auto row = [](const char* name, const VecX& x, const MatX& P) {
    std::printf("  %-22s %14.8f %12.2e %14.8f %12.2e\n", name, x(0), std::sqrt(P(0, 0)), x(1),
                std::sqrt(P(1, 1)));
  };
  std::printf("  %-22s %14.8f %12s %14.8f\n", "truth", a_true, "", b_true);
  row("batch least squares", batch.x, batch.P);
  row("recursive LS", rls.x(), rls.P());
  row("Kalman filter (Q = 0)", kf.x(), kf.P());

  fusion::examples::Checks check;
  const double rls_diff = (rls.x() - batch.x).cwiseQuotient(batch.P.diagonal().cwiseSqrt()).norm();
  const double kf_diff =
      (VecX(kf.x()) - batch.x).cwiseQuotient(batch.P.diagonal().cwiseSqrt()).norm();
  std::printf("  RLS - batch: %.2e sigma;  KF - batch: %.2e sigma\n", rls_diff, kf_diff);
  check(rls_diff < 1e-6, "RLS equals batch LS");
  check(kf_diff < 1e-4, "KF with a vague prior equals batch LS");
  check(std::abs(batch.x(0) - a_true) < 4 * std::sqrt(batch.P(0, 0)), "a within 4 sigma");
  check(std::abs(batch.x(1) - b_true) < 4 * std::sqrt(batch.P(1, 1)), "b within 4 sigma");
  std::printf("  residual sigma %.4f V (chi2/dof %.3f)\n",
              std::sqrt(batch.chi2 / batch.dof) * sigma, batch.sigma0_squared());
  return check.finish();
}
