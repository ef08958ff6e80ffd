// The local filter's sequencing (local_filter.hpp): samples in, events in time order, the IMU
// stream, publication, smoother records, the aids' reports and silent aiding. The aids are
// aid_*.cpp; the alignment, the rejoin and the master handshake local_filter_*.cpp.
#include "fusion/ins/local_filter.hpp"

#include <algorithm>
#include <cmath>
#include <sstream>
#include <utility>

#include "fusion/estimation/status.hpp"
#include "local_filter_text.hpp"

namespace fusion::ins {

using namespace local_filter_text;  // NOLINT: the filter's message helpers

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
    ++counter(FilterCount::kMeasurementRejectedLate);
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
    ++counter(FilterCount::kImuNoiseMismatch);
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
    ++counter(FilterCount::kImuRejected);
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
      ++counter(FilterCount::kImuRejectedBackwards);
      return true;
    }
    const double dt = static_cast<double>(dt_ns) * 1e-9;
    const bool gap = dt > config_.max_imu_gap_s;
    if (gap) {
      ++counter(FilterCount::kImuGaps);
      host_.warn(str("IMU gap of ", dt, " s before t = ", seconds(t),
                     " s: bridged with the last sample, covariance opened for unmeasured motion"));
      status(tl_.stateTime(), 1, "imu gap of " + std::to_string(dt) + " s bridged");
      if (ekf_.addUnmeasuredMotion(dt, config_.imu_gap_accel_std_mps2,
                                   config_.imu_gap_rate_std_radps) != estimation::Status::kOk)
        ++counter(FilterCount::kPredictFailed);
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
    if (config_.use_nhc && next_nhc_ == tg) onNhc(tg);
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
  if (tl_.propagate(ekf_, t) != estimation::Status::kOk) ++counter(FilterCount::kPredictFailed);
  if (config_.gnss_velocity_delay_ns > 0) motion_.add(t, ekf_.state().v_n - v0);  // propagation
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

void LocalFilter::report(int64_t t, Aid aid, const nav::MeasurementResult& r) {
  const std::string what = aidName(aid);
  if (r.accepted)
    ++accepted_;
  else
    ++rejected_;
  if (r.faded > 0) {
    ++counter(aid, AidCount::kReacquiredFaded);
    host_.info(str(what, " re-acquired at t = ", seconds(t),
                   " s: innovation beyond the dead-reckoned covariance, covariance scaled by ",
                   r.faded, " and the fix taken"));
  }
  if (r.reset) {
    ++recentred_;
    ++counter(aid, AidCount::kResets);
    host_.warn(str(what, ": ",
                   aid == Aid::kMagnetometer ? config_.ekf.heading_rejections_to_reset
                                             : config_.ekf.max_consecutive_rejections,
                   " rejections in a row at t = ", seconds(t),
                   " s: re-centred on the measurement"));
  }
  ++counter(aid, r.accepted ? AidCount::kAccepted : AidCount::kRejected);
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
    ++host_.counter(std::string(a.name) + "_silent");  // gnss_silent, gnss_raw_silent, mag_silent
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
  auto unused = [&](bool used, Aid aid) {
    const std::string what = aidName(aid);
    if (!used || counter(aid, AidCount::kAccepted) > 0) return;
    host_.setProblem(
        what + " unused",
        what + " aiding never used: " + std::to_string(counter(aid, AidCount::kRejected)) +
            " update(s) rejected, none accepted (none arrived, or all failed their "
            "checks)");
  };
  unused(config_.use_gnss, Aid::kGnssPosition);
  unused(config_.use_gnss_raw, Aid::kGnssPseudorange);
  unused(config_.use_mag, Aid::kMagnetometer);
}

}  // namespace fusion::ins
