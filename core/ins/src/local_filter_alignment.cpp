// The local filter before it is aligned: markers on its grid, the alignment, the start.
#include "fusion/ins/local_filter.hpp"
#include "local_filter_text.hpp"

namespace fusion::ins {

using namespace local_filter_text;  // NOLINT: the filter's message helpers

// Before alignment: markers on the publication grid, and the alignment (core/nav/alignment).
// Aligned at rest at this sample: the timeline starts at it (the next sample is the first one
// propagated).
void LocalFilter::align(int64_t t, const nav::InertialSample& s) {
  publishMarkersUpTo(t);
  if (align_.addImu(t, s))
    startFromAlignment(s);
  else
    warnNotAligned(t);
  prev_ = s;
}

// The filter starts from the alignment's state, at its instant, with `held` the IMU sample the
// interval from there begins with.
void LocalFilter::startFromAlignment(const nav::InertialSample& held) {
  const nav::AlignmentResult& r = align_.result();
  nav::InsInitialSigma sd = config_.ekf.initial;
  sd.tilt_rad = r.tilt_sigma_rad;
  sd.heading_rad = r.heading_sigma_rad;
  ekf_.initialize(r.state, r.gyro_bias, Vec3::Zero(), sd);
  if (r.mag) {
    field_test_.setReference(r.mag->field_norm, r.mag->inclination_rad);
    logMagReference();
  }
  host_.info(str("aligned at t = ", seconds(r.t_ns), " s ", r.how));
  publishMarkersUpTo(r.t_ns);
  tl_.start(r.t_ns, held);
  motion_.clear();
  next_nhc_ = nav::gridCeil(r.t_ns + 1, config_.nhc_period_ns);
  host_.clearProblem("not aligned");
}

// Markers for the grid times before t (one at t waits, as an estimate would, for the stream to
// pass it: the filter may align at t). A hole in the stamps longer than kMaxMarkerHoleNs (a wrapped
// or corrupt clock, two logs replayed back to back) gets no marker per grid time -- at 10 Hz a jump
// of a day would be 864,000 of them, minutes of publishing -- but one count and a warning: a
// reader sees the stream pass the hole at once.
void LocalFilter::publishMarkersUpTo(int64_t t) {
  const int64_t period = config_.publish_period_ns;
  if (t - next_publish_ > kMaxMarkerHoleNs) {
    const int64_t skipped = (t - next_publish_) / period;
    counter(FilterCount::kMarkersSkippedTimeJump) += skipped;
    host_.warn(str("IMU stamps jumped ", seconds(t - next_publish_),
                   " s ahead before alignment (t = ", seconds(next_publish_), " -> ", seconds(t),
                   " s): no \"no estimate\" marker for the ", skipped,
                   " grid times in between (check the IMU's clock)"));
    next_publish_ = nav::gridCeil(t, period);
  }
  for (; next_publish_ < t; next_publish_ += period)
    host_.noEstimate(next_publish_);
}

// While the filter is not aligned: a warning every minute of IMU data from 30 s past the window it
// needs.
void LocalFilter::warnNotAligned(int64_t t) {
  const int64_t window_ns = std::llround(config_.alignment.still_s * 1e9);
  if (t - first_imu_t_ < window_ns + 30'000'000'000 + next_align_warn_ns_) return;
  next_align_warn_ns_ += 60'000'000'000;
  host_.setProblem("not aligned", "not aligned after " +
                                      std::to_string(std::llround((t - first_imu_t_) * 1e-9)) +
                                      " s of IMU data: " + align_.whyNot() +
                                      "; no estimate is published until then");
}

}  // namespace fusion::ins
