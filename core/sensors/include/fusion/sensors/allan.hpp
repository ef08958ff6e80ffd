#pragma once
// Allan variance of a static sensor log (IEEE Std 952 / 1554 practice) and the noise parameters
// the filters read.
//
// allanDeviation(): the overlapping Allan deviation of a rate signal x (one axis, sampled every
// dt) at cluster times tau = m dt, m on a logarithmic grid, every m with at least 3 clusters
// (tau <= T / 3): sigma^2(tau) = sum_k (theta_{k+2m} - 2 theta_{k+m} + theta_k)^2 /
// (2 tau^2 (N - 2m)), theta the integral of x.
//
// fitNoise(): white noise of density N plus a first-order Gauss-Markov bias of stationary sigma
// and correlation time T_c (the filters' model: *_noise_density_*, *_bias_instability_*,
// bias_tau_s):   sigma^2(tau) = N^2 / tau + sigma^2 g(tau / T_c),
//   g(r) = (2 / r) (1 - (3 - 4 e^-r + e^-2r) / (2 r)).
// For each T_c on a logarithmic grid (N^2, sigma^2) follow by linear least squares on the
// relative residuals, weighted by the square root of the clusters; the T_c with the smallest
// residual wins. Also the conventional bias
// instability B = min(sigma) / 0.664 (a flicker floor), for datasheet comparison.

#include <string>
#include <vector>

#include "fusion/estimation/status.hpp"

namespace fusion::sensors {

struct AllanPoint {
  double tau_s = 0, adev = 0;
  long clusters = 0;  // N - 2m overlapping differences
};

/// Empty for fewer than 9 samples or dt <= 0.
std::vector<AllanPoint> allanDeviation(const std::vector<double>& x, double dt_s,
                                       int points_per_decade = 10);

struct NoiseParameters {
  double white_density = 0;      // N, unit / sqrt(Hz)
  double instability_sigma = 0;  // Gauss-Markov sigma, unit (0: none visible)
  double instability_tau_s = 0;  // its correlation time
  double bias_instability = 0;   // B = min adev / 0.664 (reference only)
  double tau_at_min_s = 0;
  double rms_relative_error = 0;  // of the fitted against the measured Allan variance
};

/// kDimensionMismatch (*why says so) for fewer than 10 points: a log too short.
estimation::Status fitNoise(const std::vector<AllanPoint>& adev, NoiseParameters* out,
                            std::string* why);

}  // namespace fusion::sensors
