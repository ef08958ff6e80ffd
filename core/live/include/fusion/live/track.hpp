#pragma once
// A path's history, bounded: points closer in time than the current spacing are skipped, and
// when the history is full every second point goes and the spacing doubles. An hour at 100 Hz
// and a minute at 1 Hz both end as at most `max_points` points spread over the whole run, the
// newest point always kept. Pure.
#include <cstddef>
#include <cstdint>
#include <vector>

namespace fusion::live {

struct TrackPoint {
  int64_t t_ns = 0;
  double e_m = 0, n_m = 0;  // local ENU, m
};

class Track {
 public:
  explicit Track(std::size_t max_points = 2000, int64_t min_spacing_ns = 100'000'000)
      : max_(max_points < 4 ? 4 : max_points), spacing_ns_(min_spacing_ns) {}
  void add(const TrackPoint& p);
  /// The kept points, oldest first, and the newest point if it was skipped.
  std::vector<TrackPoint> points() const;
  int64_t spacingNs() const { return spacing_ns_; }
  bool empty() const { return points_.empty() && !has_newest_; }
  const TrackPoint& newest() const { return newest_; }

 private:
  std::size_t max_;
  int64_t spacing_ns_;
  std::vector<TrackPoint> points_;
  TrackPoint newest_;
  bool has_newest_ = false;
};

/// The ellipse a horizontal 2x2 covariance (east, north; m²) draws at k sigma: semi-axes and
/// the major axis's angle from east, counter-clockwise (rad).
struct Ellipse {
  double major_m = 0, minor_m = 0, angle_rad = 0;
};
Ellipse sigmaEllipse(double var_e, double var_n, double cov_en, double k_sigma);

}  // namespace fusion::live
