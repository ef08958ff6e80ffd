#include "fusion/nav/ahrs.hpp"

#include <algorithm>
#include <cmath>

#include "fusion/nav/compass.hpp"

namespace fusion::nav {
namespace {

constexpr double kRateLowPassS = 0.25;  // the rate low-pass of the stillness test
// The window over which the tilt corrections are matched (covariance matching, updateImu), in
// tilt time constants: long enough for the error's own excursions, short enough that a gyro's
// random walk does not count as tilt error (tumble, hand-held motions of 2-16 s: NEES 1.0-1.4).
constexpr double kTiltWindowTimeConstants = 2.5;
constexpr double kTiltAttackTimeConstants = 0.25;

// q (x) exp(v): a body-frame rotation by the rotation vector v, to third order in |v|, then
// normalized (|v| is at most a few hundredths of a radian per sample in normal use). Written out
// in scalars, as dw q + s (q (x) (0, v)) with d = (dw, s v): the products with v do not wait for
// dw and s. The normalization needs no product's norm: |d| is a function of |v|^2 alone, 1 /
// |d| = 1 + |v|^4 / 384 - |v|^6 / 4608 to within 1e-17 below |v| = 0.03 rad, and 1 / |q| is one
// Newton step from |q|^2, which is 1 within rounding. A larger step (a gap, a violent turn)
// takes the exact normalization.
Quat rotateBody(const Quat& q, const Vec3& v) {
  const double n2 = v.squaredNorm();
  const double dw = 1.0 - n2 * 0.125;
  const double s = 0.5 - n2 * (0.5 / 24.0);
  const double w = q.w(), x = q.x(), y = q.y(), z = q.z();
  const double pw = -(x * v.x() + y * v.y() + z * v.z());  // q (x) (0, v)
  const double px = w * v.x() + y * v.z() - z * v.y();
  const double py = w * v.y() - x * v.z() + z * v.x();
  const double pz = w * v.z() + x * v.y() - y * v.x();
  const double rw = dw * w + s * pw, rx = dw * x + s * px, ry = dw * y + s * py,
               rz = dw * z + s * pz;
  const double qq = (w * w + x * x) + (y * y + z * z);
  double f;
  if (n2 < 1e-3 && std::abs(qq - 1.0) < 1e-6)
    f = (1.5 - 0.5 * qq) * (1.0 + n2 * n2 * (1.0 / 384 - n2 * (1.0 / 4608)));
  else
    f = 1.0 / std::sqrt(rw * rw + rx * rx + ry * ry + rz * rz);
  return Quat(rw * f, rx * f, ry * f, rz * f);
}

// min(1, max(a, p / (p + r))): the time constant's gain a, or the Kalman gain when larger. The
// comparison is made without the division (p (1 - a) > a r), so that in the steady state, where
// the time constant rules, no division lies on the variance's path from sample to sample.
double gain(double a, double p, double r) {
  return std::min(1.0, p * (1 - a) > a * r ? p / (p + r) : a);
}

// (cos h, 0, 0, sin h) (x) q: q turned about the navigation down axis by a = 2 h, normalized (as
// rotateBody: series and a Newton step for small angles).
Quat turnAboutDown(const Quat& q, double a) {
  const double h = 0.5 * a;
  double c, s;
  if (std::abs(a) < 0.1) {
    c = 1 - 0.5 * h * h;
    s = h * (1 - h * h * (1.0 / 6));
  } else {
    c = std::cos(h);
    s = std::sin(h);
  }
  const double w = q.w(), x = q.x(), y = q.y(), z = q.z();
  const double m2 = ((w * w + x * x) + (y * y + z * z)) * (c * c + s * s);  // |product|^2
  const double rw = c * w - s * z, rx = c * x - s * y, ry = c * y + s * x, rz = c * z + s * w;
  const double f = std::abs(m2 - 1.0) < 1e-6 ? 1.5 - 0.5 * m2 : 1.0 / std::sqrt(m2);
  return Quat(rw * f, rx * f, ry * f, rz * f);
}

// The first two components of R_nb v (north and east of a body-frame vector).
void rotateToNavXY(const Quat& q, const Vec3& v, double& north, double& east) {
  const double w = q.w(), x = q.x(), y = q.y(), z = q.z();
  north = (1.0 - 2.0 * (y * y + z * z)) * v.x() + 2.0 * (x * y - w * z) * v.y() +
          2.0 * (x * z + w * y) * v.z();
  east = 2.0 * (x * y + w * z) * v.x() + (1.0 - 2.0 * (x * x + z * z)) * v.y() +
         2.0 * (y * z - w * x) * v.z();
}

// The body's up direction, R_bn (0, 0, -1): minus the third row of R_nb.
Vec3 upBody(const Quat& q) {
  const double w = q.w(), x = q.x(), y = q.y(), z = q.z();
  return Vec3(-2.0 * (x * z - w * y), -2.0 * (y * z + w * x), -(1.0 - 2.0 * (x * x + y * y)));
}

double clampBias(double b, double m) {
  return std::clamp(b, -m, m);
}

}  // namespace

Ahrs::Ahrs(const AhrsConfig& c) : cfg_(c) {
  const double rthz = cfg_.gyro_noise_radps_per_rthz;
  q_arw_ = rthz * rthz;
  const double b = cfg_.gyro_bias_std_radps;
  pb_floor_ = b * b;
  r_tilt_ = std::pow(cfg_.accel_noise_mps2 / cfg_.gravity_mps2, 2);
  accel_gate_ = cfg_.accel_rejection_rad;
  cos_accel_gate_ = std::cos(std::min(accel_gate_, kPi));
  mag_gate_ = cfg_.mag_rejection_rad;
  max_bias_ = cfg_.max_bias_radps;
  stationary_rate_ = cfg_.stationary_rate_radps;
  cos_still_turn_ =
      std::cos(std::min(kPi, stationary_rate_ * std::max(1.0, cfg_.stationary_time_s)));
  // Rates (1 / time constant) for the per-sample gains: a multiplication each, not a division.
  const double tt = cfg_.tilt_time_constant_s, th = cfg_.heading_time_constant_s,
               tb = cfg_.bias_time_constant_s;
  tilt_tc2_ = tt * tt;
  heading_tc2_ = th * th;
  tilt_rate_ = 1.0 / tt;
  heading_rate_ = 1.0 / th;
  stationary_bias_rate_ = 1.0 / cfg_.stationary_bias_time_constant_s;
  tilt_window_rate_ = 1.0 / (kTiltWindowTimeConstants * tt);
  tilt_attack_rate_ = 1.0 / (kTiltAttackTimeConstants * tt);
  bias_decay_rate_ = 2.0 / tb;
  tilt_integral_rate_ = 1.0 / (tt * tb);
  heading_integral_rate_ = 1.0 / (th * tb);
  cos_declination_ = std::cos(cfg_.declination_rad);
  sin_declination_ = std::sin(cfg_.declination_rad);
  MagneticDisturbanceConfig field;
  field.magnitude_tolerance_fraction = cfg_.field_magnitude_tolerance_fraction;
  field.inclination_tolerance_rad = cfg_.field_inclination_tolerance_rad;
  field.learn_samples = 0;
  field.learn_duration_s = cfg_.field_learning_s;
  field_test_ = MagneticDisturbance(field);
  reset();
}

void Ahrs::reset() {
  state_ = AhrsState{};
  p_tilt_ = p_heading_ = 0;
  pb_tilt_ = pb_heading_ = std::pow(cfg_.gyro_bias_initial_std_radps, 2);
  last_imu_ns_ = last_mag_ns_ = last_tilt_fix_ns_ = last_heading_fix_ns_ = 0;
  accel_rejected_since_ns_ = mag_innovation_since_ns_ = still_since_ns_ = -1;
  have_imu_ = have_tilt_ = have_heading_ = tilt_recovering_ = false;
  field_test_.reset();
  tan2_inclination_ = 0;
  w_lp_ = w_anchor_ = m_anchor_ = Vec3::Zero();
  m_anchor_valid_ = bias_from_rest_ = false;
  w_sum_ = Vec3::Zero();
  w_n_ = 0;
  tilt_corrections_n_ = tilt_corrections_mean_n_ = tilt_corrections_mean2_n_ =
      Eigen::Vector2d::Zero();
  tilt_matched_var_ = 0;
  published_pb_ = -1;
  if (cfg_.field_reference_uT > 0) {
    state_.field_uT = cfg_.field_reference_uT;
    setReference(cfg_.field_reference_uT, cfg_.inclination_reference_rad);
  }
}

void Ahrs::setReference(double field, double inclination_rad) {
  state_.field_uT = field;
  state_.inclination_rad = inclination_rad;
  const double t = std::tan(inclination_rad);
  tan2_inclination_ = cfg_.use_magnetometer ? t * t : 0.0;
  field_test_.setReference(field, inclination_rad);
}

void Ahrs::initializeTilt(const Vec3& f, double) {
  Tilt tilt;
  tiltFromAccelerometer(f, tilt);
  EulerZYX e;
  e.roll = tilt.roll_rad;
  e.pitch = tilt.pitch_rad;
  e.yaw = cfg_.use_magnetometer ? 0.0 : cfg_.initial_heading_rad;
  state_.q_nb = quaternionFromEuler(e);
  p_tilt_ = r_tilt_;
  have_tilt_ = state_.tilt_known = true;
  if (!cfg_.use_magnetometer) {
    have_heading_ = true;
    p_heading_ = 0;
  }
}

inline void Ahrs::grow(double dt, double since_tilt, double since_heading) {
  p_tilt_ += (q_arw_ + 2.0 * pb_tilt_ * since_tilt) * dt;
  p_heading_ += (q_arw_ + 2.0 * pb_heading_ * since_heading) * dt;
}

inline void Ahrs::publishVariances() {
  // The model's variance (white noise, gyro bias), or what the corrections show when larger.
  state_.tilt_variance_rad2 = std::max(p_tilt_ + pb_tilt_ * tilt_tc2_, tilt_matched_var_);
  state_.heading_variance_rad2 =
      p_heading_ + pb_heading_ * heading_tc2_ + tan2_inclination_ * state_.tilt_variance_rad2;
  const double pb = std::max(pb_tilt_, pb_heading_);  // at its floor in a steady state
  if (pb != published_pb_) state_.gyro_bias_std_radps = std::sqrt(published_pb_ = pb);
}

double Ahrs::headingMeasurementVariance(double b_horizontal) const {
  const double s = cfg_.mag_noise_uT / std::max(b_horizontal, 1e-9);
  return s * s;
}

AhrsEvent Ahrs::updateImu(int64_t t, const Vec3& w_raw, const Vec3& f) {
  if (!w_raw.allFinite() || !f.allFinite()) return AhrsEvent::kNonFinite;
  const double dt =
      have_imu_ ? std::clamp(static_cast<double>(t - last_imu_ns_) * 1e-9, 0.0, 1.0) : 0.0;
  last_imu_ns_ = t;
  have_imu_ = true;
  const double g = cfg_.gravity_mps2;
  const double fn = f.norm();
  const bool magnitude_ok = std::abs(fn - g) <= cfg_.accel_magnitude_tolerance_mps2;
  if (!have_tilt_) {
    if (!magnitude_ok) return AhrsEvent::kNotInitialized;
    initializeTilt(f, fn);
    last_tilt_fix_ns_ = t;
    state_.initialized = have_heading_;
    return AhrsEvent::kNotInitialized;
  }

  // Gyro bias at rest. Stillness does not assume a known bias: the low-passed rate must stay
  // within stationary_rate_radps of its value when the still run began (a bias is constant, a
  // motion is not), be a plausible bias, and |f| be near g; with a magnetometer, the field must
  // also keep its direction in the body (updateMag), which a slow steady turn does not.
  Vec3& b = state_.gyro_bias_radps;
  w_lp_ += (w_raw - w_lp_) * std::min(1.0, dt * (1.0 / kRateLowPassS));
  if (magnitude_ok && w_lp_.cwiseAbs().maxCoeff() <= max_bias_ &&
      (still_since_ns_ < 0 ||
       (w_lp_ - w_anchor_).squaredNorm() < stationary_rate_ * stationary_rate_)) {
    if (still_since_ns_ < 0) {
      still_since_ns_ = t;
      w_anchor_ = w_lp_;
      m_anchor_valid_ = false;
      w_sum_ = Vec3::Zero();
      w_n_ = 0;
    }
    w_sum_ += w_raw;
    ++w_n_;
    state_.stationary = static_cast<double>(t - still_since_ns_) * 1e-9 >= cfg_.stationary_time_s;
    if (state_.stationary && !bias_from_rest_) {  // the first rest: the run's mean rate
      b = w_sum_ / w_n_;
      bias_from_rest_ = true;
    } else if (state_.stationary) {
      b += (w_lp_ - b) * std::min(1.0, dt * stationary_bias_rate_);
    }
    if (state_.stationary) pb_tilt_ = pb_heading_ = pb_floor_;
  } else {
    still_since_ns_ = -1;
    state_.stationary = false;
  }

  grow(dt, static_cast<double>(t - last_tilt_fix_ns_) * 1e-9,
       static_cast<double>(t - last_heading_fix_ns_) * 1e-9);

  Vec3 v = (w_raw - b) * dt;  // the body rotation of this sample
  AhrsEvent ev = AhrsEvent::kUsed;
  const Vec3 up = upBody(state_.q_nb);
  const Vec3 u = f * (1.0 / fn);
  const Vec3 c = u.cross(up);  // |c| = sin(angle); turning by c brings up onto u
  const double cosang = u.dot(up);
  const double s = p_tilt_ + pb_tilt_ * tilt_tc2_ + r_tilt_;
  // angle > max(accel_rejection_rad, 3 sqrt(s)), without trigonometry in the usual case.
  const double cos_gate = 9.0 * s > accel_gate_ * accel_gate_
                              ? std::cos(std::min(3.0 * std::sqrt(s), kPi))
                              : cos_accel_gate_;
  const bool recovering =
      std::abs(fn - g) <= cfg_.accel_recovery_tolerance_mps2 &&
      (tilt_recovering_ ||
       (accel_rejected_since_ns_ >= 0 &&
        static_cast<double>(t - accel_rejected_since_ns_) * 1e-9 >= cfg_.accel_recovery_s));
  if (!magnitude_ok) {
    ev = AhrsEvent::kAccelMagnitude;
  } else if (cosang < cos_gate && !recovering) {
    ev = AhrsEvent::kAccelAngle;
  } else {
    if (recovering) ev = AhrsEvent::kAccelRecovered;
    const double sn2 = c.squaredNorm();
    // The error as a rotation vector (|e| = the angle); c itself for small angles.
    Vec3 e = c;
    if (sn2 > 0.01) {
      const double sn = std::sqrt(sn2);
      e *= std::atan2(sn, cosang) / sn;
    }
    if (recovering) {
      // The innovation shows how far off the tilt is: take it as the variance, so the gain
      // brings the tilt back in a few samples; recovering until a sample is inside the gate.
      p_tilt_ = std::max(p_tilt_, e.squaredNorm());
      tilt_recovering_ = cosang < cos_gate;
    }
    const double k = gain(dt * tilt_rate_, p_tilt_, r_tilt_);
    v += k * e;
    p_tilt_ = (1 - k) * (1 - k) * p_tilt_ + k * k * r_tilt_;
    // Covariance matching. The white-noise model says how well the accelerometer's noise
    // averages out; a moving body's linear accelerations, correlated over seconds, do not, and
    // the tilt follows them. The corrections are the tilt error's own changes (with the gyros
    // right, the error moves only by them), so their sum in the navigation frame, about its
    // local linear trend over the last kTiltWindowTimeConstants (a steady ramp is a gyro bias being
    // learnt, which the bias term covers), varies as the tilt error does: per axis, half its
    // squared length, averaged over the same window. The published variance is the larger of the
    // two.
    if (!recovering) {
      double step_north, step_east;
      rotateToNavXY(state_.q_nb, k * e, step_north, step_east);
      tilt_corrections_n_ += Eigen::Vector2d(step_north, step_east);
      const double a = std::min(1.0, dt * tilt_window_rate_);
      tilt_corrections_mean_n_ += (tilt_corrections_n_ - tilt_corrections_mean_n_) * a;
      tilt_corrections_mean2_n_ += (tilt_corrections_mean_n_ - tilt_corrections_mean2_n_) * a;
      const Eigen::Vector2d trend = 2 * tilt_corrections_mean_n_ - tilt_corrections_mean2_n_;
      // Quick to grow (a shake begins), slow to forget: the sigma is late by a fraction of a
      // time constant, not by the whole window.
      const double d2 = 0.5 * (tilt_corrections_n_ - trend).squaredNorm();
      const double grow = std::min(1.0, dt * tilt_attack_rate_);
      tilt_matched_var_ += (d2 - tilt_matched_var_) * (d2 > tilt_matched_var_ ? grow : a);
    }
    pb_tilt_ += (pb_floor_ - pb_tilt_) * std::min(1.0, dt * bias_decay_rate_);
    last_tilt_fix_ns_ = t;
    accel_rejected_since_ns_ = -1;
    // Integral: the bias that the corrections keep undoing (not a recovery's offset).
    if (!recovering) b -= e * (dt * tilt_integral_rate_);
  }
  if (ev == AhrsEvent::kAccelMagnitude || ev == AhrsEvent::kAccelAngle) {
    if (accel_rejected_since_ns_ < 0) accel_rejected_since_ns_ = t;
  }
  for (int i = 0; i < 3; ++i)
    b[i] = clampBias(b[i], max_bias_);
  state_.accel_rejected = ev == AhrsEvent::kAccelMagnitude || ev == AhrsEvent::kAccelAngle;
  state_.q_nb = rotateBody(state_.q_nb, v);
  publishVariances();
  return ev;
}

AhrsEvent Ahrs::updateMag(int64_t t, const Vec3& m_b) {
  if (!m_b.allFinite()) return AhrsEvent::kNonFinite;
  if (!cfg_.use_magnetometer) return AhrsEvent::kMagIgnored;
  if (!have_tilt_) return AhrsEvent::kNotInitialized;
  const Vec3 m = state_.q_nb * m_b;  // the field in NED
  const double bh = std::sqrt(m.x() * m.x() + m.y() * m.y());
  const double norm = m_b.norm();
  if (!(bh > 1e-9 * norm) || norm == 0) return AhrsEvent::kFieldDisturbed;
  if (still_since_ns_ >= 0) {  // a still body sees a fixed field direction
    if (!m_anchor_valid_) {
      m_anchor_ = m_b / norm;
      m_anchor_valid_ = true;
    } else if (m_anchor_.dot(m_b) < cos_still_turn_ * norm) {
      still_since_ns_ = -1;
      state_.stationary = false;
    }
  }
  // The azimuth of the field less the declination: that of the field turned by -declination.
  const double nu = std::atan2(cos_declination_ * m.y() - sin_declination_ * m.x(),
                               cos_declination_ * m.x() + sin_declination_ * m.y());
  const double r = headingMeasurementVariance(bh);
  const double dt_mag =
      last_mag_ns_ > 0 ? std::clamp(static_cast<double>(t - last_mag_ns_) * 1e-9, 0.0, 1.0) : 0.0;
  last_mag_ns_ = t;
  // Turns the attitude about the navigation down axis by a (the heading grows by a).
  auto turn = [this](double a) { state_.q_nb = turnAboutDown(state_.q_nb, a); };
  if (!have_heading_) {
    turn(-nu);
    p_heading_ = r;
    have_heading_ = true;
    state_.initialized = true;
    last_heading_fix_ns_ = t;
  }
  AhrsEvent ev = AhrsEvent::kUsed;
  const MagneticVerdict verdict = field_test_.test(t, norm, m.z(), bh);
  if (verdict == MagneticVerdict::kLearning) {
    if (field_test_.hasReference())  // learnt with this sample
      setReference(field_test_.referenceField(), field_test_.referenceInclinationRad());
    ev = AhrsEvent::kFieldLearning;
  } else {
    const bool disturbed = verdict == MagneticVerdict::kDisturbed;
    state_.field_disturbed = disturbed;
    if (disturbed) {
      mag_innovation_since_ns_ = -1;
      return AhrsEvent::kFieldDisturbed;
    }
    const double s = p_heading_ + pb_heading_ * heading_tc2_ + r;
    if (nu * nu > std::max(mag_gate_ * mag_gate_, 9.0 * s)) {  // |nu| > max(gate, 3 sigma)
      if (mag_innovation_since_ns_ < 0) mag_innovation_since_ns_ = t;
      if (static_cast<double>(t - mag_innovation_since_ns_) * 1e-9 < cfg_.mag_recovery_s)
        return AhrsEvent::kMagInnovation;
      turn(-nu);
      p_heading_ = r;
      last_heading_fix_ns_ = t;
      mag_innovation_since_ns_ = -1;
      return AhrsEvent::kMagRecovered;
    }
  }
  mag_innovation_since_ns_ = -1;
  const double k = gain(dt_mag * heading_rate_, p_heading_, r);
  turn(-k * nu);
  p_heading_ = (1 - k) * (1 - k) * p_heading_ + k * k * r;
  if (ev == AhrsEvent::kUsed)
    pb_heading_ += (pb_floor_ - pb_heading_) * std::min(1.0, dt_mag * bias_decay_rate_);
  last_heading_fix_ns_ = t;
  // Integral on the heading axis: the rotation -nu about down, in body axes, is nu * up_b.
  Vec3& b = state_.gyro_bias_radps;
  b -= upBody(state_.q_nb) * (nu * dt_mag * heading_integral_rate_);
  for (int i = 0; i < 3; ++i)
    b[i] = clampBias(b[i], max_bias_);
  return ev;
}

}  // namespace fusion::nav
