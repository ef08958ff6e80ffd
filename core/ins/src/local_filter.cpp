// The local filter's decisions (local_filter.hpp). Moved unchanged from the ins_filter component
// (texts, counters and order of events included) so that they are tested without DDS.
#include "fusion/ins/local_filter.hpp"

#include <algorithm>
#include <cmath>
#include <sstream>
#include <utility>

#include "fusion/estimation/status.hpp"
#include "fusion/nav/compass.hpp"

namespace fusion::ins {
namespace {

constexpr double kDeg = nav::kDegToRad;

template <typename... A>
std::string str(const A&... a) {
  std::ostringstream os;
  (os << ... << a);
  return os.str();
}
std::string seconds(int64_t t_ns) {
  return std::to_string(static_cast<double>(t_ns) * 1e-9);
}

}  // namespace

LocalFilter::LocalFilter(const LocalFilterConfig& config, LocalFilterHost& host)
    : config_(config),
      host_(host),
      ekf_(config.ekf),
      align_(config.alignment),
      noise_check_(config.ekf.noise.gyro_noise_density, config.ekf.noise.accel_noise_density),
      frozen_(config.frozen_speed_mps),
      field_test_(config.field),
      rejoin_(config.rejoin) {
  if (config.given_position) align_.setPosition(*config.given_position);
  for (auto& a : aiding_)
    a.monitor = nav::AidingMonitor(config.aiding_timeout_ns);
}

void LocalFilter::push(const Sample& s) {
  if (rejoin_ && !ekf_.initialized()) keepForRejoin(s);
  if (awaiting_ == kNone && inbox_.empty()) {
    if (!process(s)) inbox_.push_back(s);
  } else {
    inbox_.push_back(s);
    drain();
  }
  if (rejoin_fused_) tryRejoin();
}

// Rejoining a running vehicle: until the filter is started, the sensor stream of the last
// rejoin_window_ns is kept; the first fused estimate of the master inside it starts the filter at
// its instant with the federated start (x_f, P_f / beta), and the kept samples after it are
// processed again. The grid times before the newest sample already had their "no estimate"
// markers: the filter publishes from the next one on.
void LocalFilter::keepForRejoin(const Sample& s) {
  rejoin_buf_.push_back(s);
  while (s.t_ns - rejoin_buf_.front().t_ns > config_.rejoin_window_ns)
    rejoin_buf_.pop_front();
}

void LocalFilter::fused(const nav::NavEstimate& e) {
  if (!rejoin_ || ekf_.initialized()) return;
  rejoin_fused_ = e;
  tryRejoin();
}

void LocalFilter::tryRejoin() {
  if (ekf_.initialized()) {  // aligned by itself meanwhile
    endRejoin();
    return;
  }
  const nav::NavEstimate& e = *rejoin_fused_;
  // The IMU samples around the fused instant: t_a <= t_f < t_b.
  const Sample *a = nullptr, *b = nullptr;
  for (const auto& s : rejoin_buf_) {
    if (s.kind != Sample::Kind::kImu) continue;
    if (s.t_ns > e.t_ns) {
      b = &s;
      break;
    }
    a = &s;
  }
  if (!b) return;  // the stream has not reached t_f yet: wait for it
  if (!a) {
    // The first ones may be for times before this process's stream began: expected. More than a
    // few: the master lags this filter's stream by more than rejoin_window_s.
    const int64_t n = ++counter("rejoin_fused_too_old");
    const std::string what =
        "rejoining: the master's fused estimate for t = " + seconds(e.t_ns) +
        " s is older than the sensor stream kept (from t = " + seconds(rejoin_buf_.front().t_ns) +
        " s); waiting for a newer one";
    if (n == 1) host_.info(what);
    if (n == 5) host_.warn(what + " (the 5th: raise rejoin_window_s?)");
    rejoin_fused_.reset();
    return;
  }
  const int64_t t_b = b->t_ns;
  if (ekf_.reset(e.s, e.bg, e.ba, e.P / ekf_.beta()) != estimation::Status::kOk ||
      !tl_.startBetween(a->t_ns, a->imu, t_b, b->imu, e.t_ns)) {
    ++counter("rejoin_refused");
    rejoin_fused_.reset();
    return;
  }
  ++counter("rejoined_from_master");
  host_.info(str("started from the master's fused state at t = ", seconds(e.t_ns),
                 " s (rejoining the running vehicle: x = x_f, P = P_f / beta), catching up to t = ",
                 seconds(rejoin_buf_.back().t_ns), " s"));
  host_.clearProblem("not aligned");
  next_nhc_ = nav::gridCeil(e.t_ns + 1, config_.nhc_period_ns);
  // Again, in order: the aiding samples from t_f on, the IMU samples from t_b on (the one at t_b
  // first, which takes the state from t_f to it).
  std::deque<Sample> again;
  for (auto& s : rejoin_buf_)
    if (s.kind != Sample::Kind::kImu ? s.t_ns >= e.t_ns : s.t_ns >= t_b)
      again.push_back(std::move(s));
  endRejoin();
  inbox_.insert(inbox_.begin(), again.begin(), again.end());
  drain();
}

void LocalFilter::endRejoin() {
  rejoin_ = false;
  rejoin_fused_.reset();
  rejoin_buf_.clear();
  rejoin_buf_.shrink_to_fit();
}

void LocalFilter::drain() {
  while (awaiting_ == kNone && !inbox_.empty()) {
    if (!process(inbox_.front())) return;
    inbox_.pop_front();
  }
}

// False: the filter stopped at a grid time to wait for the master; s must be processed again.
bool LocalFilter::process(const Sample& s) {
  if (s.kind == Sample::Kind::kImu) return onImu(s);
  if (s.kind != Sample::Kind::kNone) onMeasurement(s);
  return true;
}

// An aiding sample. Before alignment it serves the alignment at once; after, it is fused at its
// own stamp: now if the state is at that instant, else when the IMU stream reaches it.
void LocalFilter::onMeasurement(const Sample& s) {
  const int64_t t = s.t_ns;
  const bool used = s.kind == Sample::Kind::kMag       ? config_.use_mag
                    : s.kind == Sample::Kind::kGnssRaw ? config_.use_gnss_raw
                                                       : config_.use_gnss;
  // Before alignment, and for a sensor this filter does not fuse (only checked and counted),
  // nothing depends on the state's instant: no interval is split for it.
  if (!ekf_.initialized() || !used) {
    apply(s);
    return;
  }
  if (t < tl_.stateTime()) {  // the ordered stream cannot do this; a foreign publisher can
    ++counter("measurement_rejected_late");
    if (++late_logged_ <= 10)
      host_.warn(str(s.kind == Sample::Kind::kMag ? "mag" : "gnss", " sample at t = ", seconds(t),
                     " s is behind the filter's time ", seconds(tl_.stateTime()),
                     " s: not fused (is the input the synchronizer's ordered stream?)"));
    return;
  }
  if (t == tl_.stateTime() && pending_.empty()) {
    apply(s);
    return;
  }
  pending_.push_back(Pending{t, s});
}

void LocalFilter::apply(const Sample& s) {
  if (s.kind == Sample::Kind::kMag)
    onMag(s.t_ns, s.mag_uT);
  else if (s.kind == Sample::Kind::kGnssRaw)
    onGnssRaw(s.t_ns, *s.raw);
  else
    onGnss(s.t_ns, s.fix);
}

// The IMU driver publishes each sample's covariance (its noise density squared times its rate);
// this filter's process noise comes from its own configuration. Two descriptions of one sensor
// that disagree by more than 2x mean one is wrong (the multicopter ran with the defaults, half
// and a third of its IMU's noise, and was overconfident): nav::ImuNoiseCheck compares them once,
// after 200 samples, and the mismatch is warned.
void LocalFilter::checkImuNoise(const Sample& s) {
  const auto v = noise_check_.add(s.t_ns, s.gyro_variance, s.accel_variance);
  if (!v) return;
  const nav::InsNoise& own = config_.ekf.noise;
  const double mine[2] = {own.gyro_noise_density, own.accel_noise_density};
  const char* what[2] = {"gyro", "accelerometer"};
  const char* param[2] = {"gyro_noise_density_dps_rthz", "accel_noise_density_mps2_rthz"};
  const double unit[2] = {kDeg, 1.0};
  const char* unit_name[2] = {"deg/s/rtHz", "m/s^2/rtHz"};
  for (int i = 0; i < 2; ++i) {
    if (!v->mismatch[i]) continue;
    ++counter("imu_noise_mismatch");
    host_.warn(str("the IMU's ", what[i], " noise: its samples' covariance says ",
                   v->implied_density[i] / unit[i], " ", unit_name[i], " at the measured ",
                   v->rate_hz, " Hz, this filter assumes ", mine[i] / unit[i], " (", v->ratio[i],
                   "x): one of the two descriptions of the sensor is wrong; set ", param[i],
                   " of the imu driver (with its nominal_rate_hz) and of this filter to the "
                   "sensor's (`fusion allan` measures it)"));
  }
}

bool LocalFilter::onImu(const Sample& smp) {
  const int64_t t = smp.t_ns;
  const nav::InertialSample& s = smp.imu;
  if (!s.w_ib_b.allFinite() || !s.f_b.allFinite()) {
    ++counter("imu_rejected");
    return true;
  }
  checkImuNoise(smp);
  if (first_imu_t_ == kNone) {
    first_imu_t_ = t;
    next_publish_ = nav::gridCeil(t, config_.publish_period_ns);
  }
  if (!ekf_.initialized()) {
    align(t, s);
    return true;
  }
  if (t != tl_.imuTime()) {  // (equal: the sample the filter stopped in, resumed)
    const int64_t dt_ns = t - tl_.imuTime();
    if (dt_ns <= 0) {
      ++counter("imu_rejected_backwards");
      return true;
    }
    const double dt = static_cast<double>(dt_ns) * 1e-9;
    const bool gap = dt > config_.max_imu_gap_s;
    if (gap) {
      ++counter("imu_gaps");
      host_.warn(str("IMU gap of ", dt, " s before t = ", seconds(t),
                     " s: bridged with the last sample, covariance opened for unmeasured motion"));
      status(tl_.stateTime(), 1, "imu gap of " + std::to_string(dt) + " s bridged");
      if (ekf_.addUnmeasuredMotion(dt, config_.imu_gap_accel_std_mps2,
                                   config_.imu_gap_rate_std_radps) != estimation::Status::kOk)
        ++counter("predict_failed");
    }
    tl_.pushImu(t, s, gap);
  }
  if (!advance(t)) return false;
  checkSilentAiding(t);  // after the events before t, so health stays in stamp order
  return true;
}

// Runs every event up to the newest IMU sample t_k in time order -- measurements at their stamps,
// then the constraint and the publication on their exact grid times -- with the state propagated
// to each event's instant. A grid time equal to t_k waits for the stream to pass it (a measurement
// stamped t_k may still come). False: stopped at a master grid time, waiting.
bool LocalFilter::advance(int64_t t_k) {
  for (;;) {
    const int64_t tm = pending_.empty() ? kNever : pending_.front().t;
    const int64_t tg = config_.use_nhc ? std::min(next_publish_, next_nhc_) : next_publish_;
    if (tm <= t_k && tm <= tg) {
      propagateTo(tm);
      apply(pending_.front().s);
      pending_.pop_front();
      continue;
    }
    if (tg >= t_k) break;
    propagateTo(tg);
    if (config_.use_nhc && next_nhc_ == tg) {
      recordBegin(tg);
      report(tg, "nhc",
             ekf_.updateNonHolonomic(config_.nhc_sigma_mps, config_.nhc_vertical_sigma_mps));
      recordEnd(tg, false);
      next_nhc_ += config_.nhc_period_ns;
    }
    if (next_publish_ == tg) {
      publish(tg);
      next_publish_ += config_.publish_period_ns;
      if (waitForMaster(tg)) return false;
    }
  }
  propagateTo(t_k);
  return true;
}

void LocalFilter::propagateTo(int64_t t) {
  const Vec3 v0 = ekf_.state().v_n;
  if (tl_.propagate(ekf_, t) != estimation::Status::kOk) ++counter("predict_failed");
  if (config_.gnss_velocity_delay_ns > 0) motion_.add(t, ekf_.state().v_n - v0);  // propagation
}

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
    counter("markers_skipped_time_jump") += skipped;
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

// Fusion-reset mode: after publishing a master grid time the filter waits for the master's command
// for it, so a reset is applied at the instant it was computed for, and every later output
// contains it whatever the delivery timing. True: now waiting.
bool LocalFilter::waitForMaster(int64_t t) {
  const int64_t period = config_.master_period_ns;
  if (period == 0 || master_presumed_dead_ || t % period != 0) return false;
  early_.erase(early_.begin(), early_.lower_bound(t));  // for times already passed
  if (!early_.empty()) {
    // The master decided t (or later) before this filter published t. Its commands come in
    // order, one per grid time: the one for t is here, or none will come for t.
    if (early_.begin()->first == t) {
      const Command c = early_.begin()->second;
      early_.erase(early_.begin());
      applyCommand(c);
    } else {
      ++counter("master_command_missing");
    }
    return false;
  }
  awaiting_ = t;
  return true;
}

void LocalFilter::command(const Command& c) {
  const int64_t t = c.t_ns;
  if (master_presumed_dead_) {
    master_presumed_dead_ = false;
    host_.info("the master's commands are back (t = " + seconds(t) + " s)");
  }
  if (config_.master_period_ns == 0) {
    if (c.reset && ++counter("reset_refused_no_fusion_reset_master") <= 5)
      host_.warn(str("reset from ", c.source, " for t = ", seconds(t),
                     " s refused: no integration_filter in fusion_reset mode lists this filter in "
                     "the launch file"));
    return;
  }
  if (t == awaiting_) {
    applyCommand(c);
    awaiting_ = kNone;
    drain();
    return;
  }
  if (ekf_.initialized() && t > tl_.stateTime()) {
    // The master decided t before this filter published it (it had taken this filter as dead):
    // kept for when the filter gets there, a bounded number of grid times ahead.
    early_[t] = c;
    if (early_.size() > kMaxEarlyCommands) {
      early_.erase(early_.begin());
      ++counter("early_commands_dropped");
    }
    if (awaiting_ != kNone) {  // a command for a later time: none is coming for awaiting_
      ++counter("master_command_missing");
      awaiting_ = kNone;
      drain();
    }
    return;
  }
  if (c.reset && awaiting_ == kNone && ekf_.initialized()) {
    ++counter("reset_refused_not_at_its_time");
    if (++late_logged_ <= 10)
      host_.warn(str("reset for t = ", seconds(t), " s refused: the filter is at t = ",
                     seconds(tl_.stateTime()), " s (it did not wait for that time)"));
  }
}

void LocalFilter::presumeMasterDead() {
  if (awaiting_ == kNone) return;
  master_presumed_dead_ = true;
  awaiting_ = kNone;
  drain();
}

// The master's command for the grid time this filter waits at (its state is exactly there): a
// fusion reset (x_f, and this filter's share of P_f: P_f / beta), or "none".
void LocalFilter::applyCommand(const Command& c) {
  if (!c.reset) return;
  if (!c.invalid.empty()) {
    if (++counter("reset_rejected") <= 5)
      host_.warn("fusion reset for t = " + seconds(c.t_ns) + " s refused: " + c.invalid +
                 " (counted as reset_rejected)");
    return;
  }
  const nav::NavEstimate& f = c.fused;
  recordBegin(c.t_ns);
  const auto st = ekf_.reset(f.s, f.bg, f.ba, f.P / ekf_.beta());
  recordEnd(c.t_ns, false);
  if (st == estimation::Status::kOk) {
    ++resets_;
    ++counter("fusion_resets");
  } else {
    ++counter("reset_rejected");
  }
}

void LocalFilter::onMag(int64_t t, const Vec3& m_b) {
  const double norm = m_b.norm();
  if (!m_b.allFinite() || !field_test_.inBounds(norm)) {
    ++counter("mag_rejected_disturbed");
    return;
  }
  if (!ekf_.initialized()) {
    align_.addMag(t, m_b);
    return;
  }
  if (!config_.use_mag) return;
  const nav::EulerZYX e = nav::eulerFromQuaternion(ekf_.state().q_nb);
  nav::CompassSolution cs;
  const double decl = config_.declination_rad;
  if (nav::headingFromTilt({e.roll, e.pitch}, m_b, decl, cs) != estimation::Status::kOk) {
    ++counter("mag_rejected_disturbed");
    return;
  }
  // Disturbance: the field's magnitude or inclination off the reference (learnt at alignment, or
  // from the first samples after it): a new hard iron, a ferrous load, a current.
  switch (field_test_.test(t, cs.field_norm, cs.inclination_rad)) {
    case nav::MagneticVerdict::kLearning:
      if (field_test_.hasReference()) logMagReference();
      return;
    case nav::MagneticVerdict::kDisturbed:
      ++counter("mag_rejected_disturbed");
      return;  // not heard: a lasting disturbance is reported like a silent sensor
    case nav::MagneticVerdict::kClean:
      break;
  }
  const double ref_norm = field_test_.referenceField();
  const double ref_incl = field_test_.referenceInclinationRad();
  recordBegin(t);
  // The Jacobian's field is the reference (its inclination learnt at alignment), not the sample:
  // see InsEkf::updateMagneticHeading.
  const double ci = std::cos(ref_incl);
  const Vec3 field_n =
      ref_norm * Vec3(ci * std::cos(decl), ci * std::sin(decl), std::sin(ref_incl));
  const auto r =
      ekf_.updateMagneticHeading(cs.heading_rad, config_.mag_heading_variance_rad2, field_n);
  recordEnd(t, false);
  if (r.accepted) aidingHeard(t, kMag);
  report(t, "mag", r);
}

void LocalFilter::logMagReference() {
  host_.info(str("magnetometer reference: field ", field_test_.referenceField(), ", inclination ",
                 field_test_.referenceInclinationRad() / kDeg, " deg"));
}

void LocalFilter::onGnss(int64_t t, const GnssFix& g) {
  const nav::wgs84::Geodetic pos = nav::wgs84::fromDegrees(g.lat_deg, g.lon_deg, g.alt_m);
  const double pf = config_.gnss_position_std_floor_m, vf = config_.gnss_velocity_std_floor_mps;
  Mat3 Rp = g.position_covariance_ned;
  for (int i = 0; i < 3; ++i)
    Rp(i, i) = std::max(Rp(i, i), pf * pf);
  if (!std::isfinite(pos.lat_rad) || !Rp.allFinite()) {
    ++counter("gnss_rejected_invalid");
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
    ++counter("gnss_rejected_frozen");
    ++rejected_;
    return;
  }
  recordBegin(t);  // position and velocity: one smoother record
  const auto rp = ekf_.updatePosition(pos, Rp);
  if (rp.accepted) aidingHeard(t, kGnss);
  report(t, "gnss_pos", rp);
  Vec3 v = g.velocity_ned_mps;
  bool use_v = v.allFinite();
  if (use_v && config_.gnss_velocity_delay_ns > 0) {  // the velocity of t - delay, moved to t
    const auto dv = motion_.velocityChange(t - config_.gnss_velocity_delay_ns, t);
    if (dv)
      v += *dv;
    else
      ++counter("gnss_vel_skipped_delay_unknown");  // the filter started less than a delay ago
    use_v = dv.has_value();
  }
  if (use_v) report(t, "gnss_vel", ekf_.updateVelocity(v, Rv));
  recordEnd(t, false);
}

// Tightly coupled: every satellite with a pseudorange and a variance, corrected with the
// satellite's clock, TGD and the driver's modelled atmosphere, fused one by one with the receiver
// clock (core/gnss/tight_coupling). Before alignment raw epochs are not used (the alignment takes
// fixes: give the synchronizer the receiver's gnss stream too).
void LocalFilter::onGnssRaw(int64_t t, const RawEpoch& obs) {
  if (!ekf_.initialized() || !config_.use_gnss_raw) return;
  ++counter("gnss_raw_epochs");
  recordBegin(t);
  const gnss::TightCouplingResult r =
      gnss::fuseRanges(ekf_, obs, config_.tight_coupling, &raw_refusals_);
  recordEnd(t, false);
  counter("gnss_raw_pseudorange_accepted") += r.pseudoranges_used;
  counter("gnss_raw_pseudorange_rejected") += r.pseudoranges_rejected;
  counter("gnss_raw_range_rate_accepted") += r.range_rates_used;
  counter("gnss_raw_range_rate_rejected") += r.range_rates_rejected;
  counter("gnss_raw_below_mask") += r.below_mask;
  accepted_ += static_cast<uint64_t>(r.pseudoranges_used + r.range_rates_used);
  rejected_ += static_cast<uint64_t>(r.pseudoranges_rejected + r.range_rates_rejected);
  if (r.clock_started)
    host_.info(str("gnss_raw: receiver clock started at t = ", seconds(t), " s: bias ",
                   ekf_.receiverClock()(0), " m, drift ", ekf_.receiverClock()(1), " m/s"));
  if (r.clock_jump) {
    ++counter("gnss_raw_clock_jumps");
    host_.warn(str("gnss_raw: receiver clock jump at t = ", seconds(t),
                   " s: every residual agreed on one offset; clock re-started at ",
                   ekf_.receiverClock()(0), " m"));
  }
  if (r.reset) {
    ++recentred_;
    ++counter("gnss_raw_resets");
    host_.warn(str("gnss_raw: ", config_.ekf.max_consecutive_rejections,
                   " rejections in a row at t = ", seconds(t),
                   " s: re-centred on the measurement"));
  }
  if (r.pseudoranges_used > 0) aidingHeard(t, kGnssRaw);
  for (const auto& [prn, lambda] : r.reacquired) {
    const auto n = ++counter("gnss_raw_reacquired");
    if (n <= 10 || n % 100 == 0)
      host_.warn(
          str("gnss_raw: G", prn, " refused in ", config_.tight_coupling.refusals_to_reacquire,
              " epochs in a row while the others fit, re-acquired at t = ", seconds(t),
              " s (covariance scaled by ", lambda,
              "): the estimate had left its range (drift along what only it sees, or a "
              "receiver clock model too tight: clock_frequency_psd_m2ps3)",
              n == 10 ? "; further ones counted in gnss_raw_reacquired, every 100th logged" : ""));
  }
  nav::MeasurementResult summary;
  summary.accepted = r.pseudoranges_used > 0;
  summary.nis = r.max_nis;
  summary.dof = 1;
  status(t, summary.accepted ? 0 : 1,
         str("gnss_raw: ", r.pseudoranges_used, " pseudoranges and ", r.range_rates_used,
             " range rates fused, ", r.pseudoranges_rejected + r.range_rates_rejected,
             " rejected, ", r.below_mask, " below the mask (largest NIS ", r.max_nis, ")"),
         &summary);
}

// Smoother records: the estimate before and after an epoch's updates, and the transition since
// the previous record.
void LocalFilter::recordBegin(int64_t t) {
  if (!config_.smoother_records) return;
  rec_.prior = nav::estimateOf(ekf_, t);
  rec_.phi = ekf_.takeTransition();
}
void LocalFilter::recordEnd(int64_t t, bool output) {
  if (!config_.smoother_records) return;
  rec_.posterior = nav::estimateOf(ekf_, t);
  rec_.output = output;
  host_.record(rec_);
}

void LocalFilter::report(int64_t t, const std::string& what, const nav::MeasurementResult& r) {
  if (r.accepted)
    ++accepted_;
  else
    ++rejected_;
  if (r.faded > 0) {
    ++counter(what + "_reacquired_faded");
    host_.info(str(what, " re-acquired at t = ", seconds(t),
                   " s: innovation beyond the dead-reckoned covariance, covariance scaled by ",
                   r.faded, " and the fix taken"));
  }
  if (r.reset) {
    ++recentred_;
    ++counter(what + "_resets");
    host_.warn(str(what, ": ",
                   what == "mag" ? config_.ekf.heading_rejections_to_reset
                                 : config_.ekf.max_consecutive_rejections,
                   " rejections in a row at t = ", seconds(t),
                   " s: re-centred on the measurement"));
  }
  ++counter(what + (r.accepted ? "_accepted" : "_rejected"));
  status(t, r.accepted ? 0 : 1,
         what + (r.accepted ? "" : std::string(" rejected: ") + estimation::toString(r.status)),
         &r);
}

// Silent aiding: a sensor this filter uses that has not given an accepted update for
// aiding_timeout_ns of IMU time (no samples, or all disturbed, frozen or gated out) is reported
// (health, log, the host's silentAiding) once, and again when it is back.
void LocalFilter::checkSilentAiding(int64_t t) {
  const bool used[] = {config_.use_gnss, config_.use_gnss_raw, config_.use_mag};
  for (int k = 0; k < kAidingSensors; ++k) {
    Aiding& a = aiding_[k];
    if (!used[k] || !a.monitor.check(t)) continue;
    if (k == kGnss) ekf_.armReacquisition();
    ++counter(std::string(a.name) + "_silent");
    const std::string m = std::string(a.name) + " silent: no usable sample since t = " +
                          seconds(a.monitor.lastHeardNs()) +
                          " s (none arrived, or all failed their checks); dead reckoning";
    host_.warn(m);
    status(t, 1, m);
    updateSilentAiding();
  }
}

void LocalFilter::aidingHeard(int64_t t, int k) {
  Aiding& a = aiding_[k];
  const int64_t last = a.monitor.lastHeardNs();
  if (a.monitor.heard(t)) {
    host_.info(str(a.name, " back at t = ", seconds(t), " s after ", (t - last) * 1e-9, " s"));
    status(t, 0, std::string(a.name) + " back");
    updateSilentAiding();
  }
}

void LocalFilter::updateSilentAiding() {
  std::string m;
  for (const auto& a : aiding_)
    if (a.monitor.silent()) m += std::string(a.name) + " silent ";
  host_.silentAiding(m);
}

void LocalFilter::publish(int64_t t) {
  recordBegin(t);
  recordEnd(t, true);
  host_.estimate(t);
}

void LocalFilter::endOfRun() {
  if (!ekf_.initialized()) {
    host_.setProblem("not aligned",
                     first_imu_t_ == kNone
                         ? "never aligned: no IMU sample arrived (is the synchronizer's `sync` "
                           "topic published?)"
                         : "never aligned: " + align_.whyNot());
    return;
  }
  auto unused = [&](bool used, const char* what) {
    if (!used || counter(std::string(what) + "_accepted") > 0) return;
    host_.setProblem(std::string(what) + " unused",
                     std::string(what) + " aiding never used: " +
                         std::to_string(counter(std::string(what) + "_rejected")) +
                         " update(s) rejected, none accepted (none arrived, or all failed their "
                         "checks)");
  };
  unused(config_.use_gnss, "gnss_pos");
  unused(config_.use_gnss_raw, "gnss_raw_pseudorange");
  unused(config_.use_mag, "mag");
}

}  // namespace fusion::ins
