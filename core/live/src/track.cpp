#include "fusion/live/track.hpp"

#include <algorithm>
#include <cmath>

namespace fusion::live {

void Track::add(const TrackPoint& p) {
  newest_ = p;
  has_newest_ = true;
  if (!points_.empty() && p.t_ns - points_.back().t_ns < spacing_ns_ &&
      p.t_ns >= points_.back().t_ns)
    return;
  points_.push_back(p);
  if (points_.size() < max_) return;
  // Full: keep every second point (the first and the newest stay), twice the spacing.
  std::vector<TrackPoint> kept;
  kept.reserve(max_ / 2 + 2);
  for (std::size_t i = 0; i + 1 < points_.size(); i += 2)
    kept.push_back(points_[i]);
  kept.push_back(points_.back());
  points_.swap(kept);
  spacing_ns_ *= 2;
}

std::vector<TrackPoint> Track::points() const {
  std::vector<TrackPoint> out = points_;
  if (has_newest_ && (out.empty() || out.back().t_ns != newest_.t_ns)) out.push_back(newest_);
  return out;
}

Ellipse sigmaEllipse(double var_e, double var_n, double cov_en, double k_sigma) {
  // Eigenvalues of [[e, c], [c, n]] in closed form; a non-finite or negative one draws nothing.
  const double mean = 0.5 * (var_e + var_n);
  const double half = 0.5 * (var_e - var_n);
  const double r = std::sqrt(half * half + cov_en * cov_en);
  const double l1 = mean + r, l2 = mean - r;
  Ellipse out;
  if (!std::isfinite(l1) || !std::isfinite(l2)) return out;
  out.major_m = k_sigma * std::sqrt(std::max(l1, 0.0));
  out.minor_m = k_sigma * std::sqrt(std::max(l2, 0.0));
  out.angle_rad = 0.5 * std::atan2(2 * cov_en, var_e - var_n);
  return out;
}

}  // namespace fusion::live
