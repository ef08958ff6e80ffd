#include "fusion/estimation/consistency.hpp"

#include <algorithm>
#include <string>

namespace fusion::estimation {
namespace {

constexpr double kEps = 1e-16;
constexpr double kTiny = 1e-300;
constexpr int kMaxIterations = 1000000;

// log of x^a e^-x / Gamma(a), the common prefactor of both series.
double logPrefactor(double a, double x) {
  return a * std::log(x) - x - std::lgamma(a);
}

// P(a, x) by its power series; converges for x < a + 1.
double gammaPSeries(double a, double x) {
  double term = 1.0 / a, sum = term;
  for (int n = 1; n < kMaxIterations; ++n) {
    term *= x / (a + n);
    sum += term;
    if (std::abs(term) < std::abs(sum) * kEps) break;
  }
  return sum * std::exp(logPrefactor(a, x));
}

// Q(a, x) by its continued fraction (modified Lentz); converges for x >= a + 1.
double gammaQFraction(double a, double x) {
  double b = x + 1.0 - a, c = 1.0 / kTiny, d = 1.0 / b, h = d;
  for (int i = 1; i < kMaxIterations; ++i) {
    const double an = -i * (i - a);
    b += 2.0;
    d = an * d + b;
    if (std::abs(d) < kTiny) d = kTiny;
    c = b + an / c;
    if (std::abs(c) < kTiny) c = kTiny;
    d = 1.0 / d;
    const double delta = d * c;
    h *= delta;
    if (std::abs(delta - 1.0) < kEps) break;
  }
  return std::exp(logPrefactor(a, x)) * h;
}

double chiSquareLogPdf(double x, double dof) {
  const double k2 = 0.5 * dof;
  return (k2 - 1.0) * std::log(x) - 0.5 * x - k2 * std::log(2.0) - std::lgamma(k2);
}

}  // namespace

double regularizedGammaP(double a, double x) {
  if (!(a > 0) || !(x >= 0) || !std::isfinite(a)) return std::numeric_limits<double>::quiet_NaN();
  if (x == 0) return 0.0;
  if (std::isinf(x)) return 1.0;
  return x < a + 1.0 ? gammaPSeries(a, x) : 1.0 - gammaQFraction(a, x);
}

double regularizedGammaQ(double a, double x) {
  if (!(a > 0) || !(x >= 0) || !std::isfinite(a)) return std::numeric_limits<double>::quiet_NaN();
  if (x == 0) return 1.0;
  if (std::isinf(x)) return 0.0;
  return x < a + 1.0 ? 1.0 - gammaPSeries(a, x) : gammaQFraction(a, x);
}

double chiSquareCdf(double x, double dof) {
  if (x <= 0 && dof > 0) return 0.0;
  return regularizedGammaP(0.5 * dof, 0.5 * x);
}

double chiSquareSurvival(double x, double dof) {
  if (x <= 0 && dof > 0) return 1.0;
  return regularizedGammaQ(0.5 * dof, 0.5 * x);
}

double chiSquareQuantile(double p, double dof) {
  if (!(p > 0.0 && p < 1.0))
    throw ConfigError("chi_square.probability", "must be in (0, 1)", std::to_string(p));
  if (!(dof > 0.0) || !std::isfinite(dof))
    throw ConfigError("chi_square.dof", "must be a positive finite number", std::to_string(dof));
  // Solve g(x) = 0 with g increasing: lower tail for p <= 0.5, upper tail otherwise (so that
  // 1 - p near 1e-6 keeps its digits).
  const bool lower_tail = p <= 0.5;
  const double target = lower_tail ? p : 1.0 - p;
  auto g = [&](double x) {
    return lower_tail ? chiSquareCdf(x, dof) - target : target - chiSquareSurvival(x, dof);
  };
  // Bracket the root.
  double lo = 0.0, hi = std::max(1.0, dof);
  while (g(hi) < 0) {
    lo = hi;
    hi *= 2.0;
  }
  // Newton steps from the middle of the bracket, falling back to bisection when a step leaves
  // the bracket. g'(x) is the chi-square density either way.
  double x = 0.5 * (lo + hi);
  // Tolerances are relative: small dof and small p put the quantile near 1e-16.
  for (int it = 0; it < 2000; ++it) {
    const double gx = g(x);
    if (gx == 0) return x;
    if (gx < 0)
      lo = x;
    else
      hi = x;
    const double slope = std::exp(chiSquareLogPdf(x, dof));
    double next = x - gx / slope;
    if (!(next > lo && next < hi) || !std::isfinite(next)) next = 0.5 * (lo + hi);
    if (std::abs(next - x) <= 1e-14 * next || hi - lo <= 1e-15 * hi) return next;
    x = next;
  }
  return x;
}

ChiSquareBounds averageChiSquareBounds(int dof, int samples, double confidence) {
  if (dof < 1) throw ConfigError("consistency.dof", "must be >= 1", std::to_string(dof));
  if (samples < 1)
    throw ConfigError("consistency.samples", "must be >= 1", std::to_string(samples));
  if (!(confidence > 0 && confidence < 1))
    throw ConfigError("consistency.confidence", "must be in (0, 1)", std::to_string(confidence));
  const double total = static_cast<double>(dof) * samples;
  const double tail = 0.5 * (1.0 - confidence);
  return {chiSquareQuantile(tail, total) / samples, chiSquareQuantile(1.0 - tail, total) / samples};
}

}  // namespace fusion::estimation
