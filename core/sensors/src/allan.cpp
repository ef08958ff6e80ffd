#include "fusion/sensors/allan.hpp"

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>

namespace fusion::sensors {

std::vector<AllanPoint> allanDeviation(const std::vector<double>& x, double dt,
                                       int points_per_decade) {
  std::vector<AllanPoint> out;
  const long n = static_cast<long>(x.size());
  if (n < 9 || !(dt > 0) || points_per_decade < 1) return out;
  std::vector<double> theta(static_cast<std::size_t>(n) + 1, 0.0);  // integral, theta_0 = 0
  for (long i = 0; i < n; ++i)
    theta[i + 1] = theta[i] + x[i] * dt;
  long last = 0;
  for (int k = 0;; ++k) {
    const long m = std::max(last + 1, std::lround(std::pow(10.0, double(k) / points_per_decade)));
    if (3 * m > n) break;
    last = m;
    const long terms = n + 1 - 2 * m;
    double sum = 0;
    for (long j = 0; j < terms; ++j) {
      const double d = theta[j + 2 * m] - 2 * theta[j + m] + theta[j];
      sum += d * d;
    }
    const double tau = m * dt;
    out.push_back({tau, std::sqrt(sum / (2.0 * tau * tau * static_cast<double>(terms))), terms});
  }
  return out;
}

estimation::Status fitNoise(const std::vector<AllanPoint>& a, NoiseParameters* out,
                            std::string* why) {
  if (a.size() < 10) {
    if (why)
      *why = std::to_string(a.size()) +
             " Allan points: at least 10 needed (a static log of some minutes at least)";
    return estimation::Status::kDimensionMismatch;
  }
  NoiseParameters best;
  double best_err = INFINITY;
  auto g = [](double r) {
    return (2.0 / r) * (1.0 - (3.0 - 4.0 * std::exp(-r) + std::exp(-2.0 * r)) / (2.0 * r));
  };
  const double tau_lo = a.front().tau_s, tau_hi = a.back().tau_s;
  const int n = static_cast<int>(a.size());
  // Correlation times from 2 taus of the shortest to the longest tau, 40 per decade; and "none".
  std::vector<double> tcs = {0};
  for (double tc = 2 * tau_lo; tc <= tau_hi; tc *= std::pow(10.0, 1.0 / 40))
    tcs.push_back(tc);
  for (double tc : tcs) {
    Eigen::MatrixXd H(n, tc > 0 ? 2 : 1);
    Eigen::VectorXd z = Eigen::VectorXd::Ones(n);
    for (int i = 0; i < n; ++i) {
      // Relative residuals, weighted by the square root of the independent clusters (about
      // T / tau): the long taus are the noisiest estimates.
      const double av = a[i].adev * a[i].adev / std::sqrt(tau_lo / a[i].tau_s);
      H(i, 0) = 1.0 / a[i].tau_s / av;
      if (tc > 0) H(i, 1) = g(a[i].tau_s / tc) / av;
      z(i) = std::sqrt(tau_lo / a[i].tau_s);
    }
    Eigen::VectorXd c = H.colPivHouseholderQr().solve(z);
    if (!(c(0) > 0) || (tc > 0 && !(c(1) > 0))) continue;  // both must be variances
    const double err = std::sqrt((H * c - z).squaredNorm() / n);
    if (err < best_err) {
      best_err = err;
      best = NoiseParameters{};
      best.white_density = std::sqrt(c(0));
      if (tc > 0) {
        best.instability_sigma = std::sqrt(c(1));
        best.instability_tau_s = tc;
      }
    }
  }
  if (!std::isfinite(best_err)) {
    if (why) *why = "no white-noise + Gauss-Markov model fits the Allan deviation";
    return estimation::Status::kNotConverged;
  }
  const auto mn = std::min_element(
      a.begin(), a.end(), [](const AllanPoint& x, const AllanPoint& y) { return x.adev < y.adev; });
  best.bias_instability = mn->adev / 0.664;
  best.tau_at_min_s = mn->tau_s;
  best.rms_relative_error = best_err;
  *out = best;
  return estimation::Status::kOk;
}

}  // namespace fusion::sensors
