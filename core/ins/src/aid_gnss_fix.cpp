// The local filter's GNSS fix aid (loosely coupled): position and velocity, the receiver's
// velocity delay, a frozen receiver refused.
#include "fusion/ins/local_filter.hpp"

#include <algorithm>
#include <cmath>
#include "local_filter_text.hpp"

namespace fusion::ins {

using namespace local_filter_text;  // NOLINT: the filter's message helpers

void LocalFilter::onGnss(int64_t t, const GnssFix& g) {
  const nav::wgs84::Geodetic pos = nav::wgs84::fromDegrees(g.lat_deg, g.lon_deg, g.alt_m);
  const double pf = config_.gnss_position_std_floor_m, vf = config_.gnss_velocity_std_floor_mps;
  Mat3 Rp = g.position_covariance_ned;
  for (int i = 0; i < 3; ++i)
    Rp(i, i) = std::max(Rp(i, i), pf * pf);
  if (!std::isfinite(pos.lat_rad) || !Rp.allFinite()) {
    ++counter(FilterCount::kGnssRejectedInvalid);
    return;
  }
  Mat3 Rv = g.velocity_covariance_ned;
  for (int i = 0; i < 3; ++i)
    Rv(i, i) = std::max(Rv(i, i), vf * vf);
  if (!ekf_.initialized()) {
    // Position, and motion: a moving fix is not still; gnss_course aligns on a fast one.
    if (align_.addGnss(t, pos, g.velocity_ned_mps, Rv)) startFromAlignment(prev_);
    return;
  }
  if (!config_.use_gnss) return;
  // Frozen receiver: the very same position again while this filter says the vehicle moves.
  if (frozen_.frozen(g.lat_deg, g.lon_deg, g.alt_m, ekf_.state().v_n.norm())) {
    ++counter(FilterCount::kGnssRejectedFrozen);
    ++rejected_;
    return;
  }
  recordBegin(t);  // position and velocity: one smoother record
  const auto rp = ekf_.updatePosition(pos, Rp);
  if (rp.accepted) aidingHeard(t, kGnss);
  report(t, Aid::kGnssPosition, rp);
  Vec3 v = g.velocity_ned_mps;
  bool use_v = v.allFinite();
  if (use_v && config_.gnss_velocity_delay_ns > 0) {  // the velocity of t - delay, moved to t
    const auto dv = motion_.velocityChange(t - config_.gnss_velocity_delay_ns, t);
    if (dv)
      v += *dv;
    else
      ++counter(
          FilterCount::kGnssVelSkippedDelayUnknown);  // the filter started less than a delay ago
    use_v = dv.has_value();
  }
  if (use_v) report(t, Aid::kGnssVelocity, ekf_.updateVelocity(v, Rv));
  recordEnd(t, false);
}

}  // namespace fusion::ins
