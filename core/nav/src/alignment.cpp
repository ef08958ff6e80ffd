#include "fusion/nav/alignment.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "fusion/nav/ins_ekf.hpp"
#include "fusion/nav/rotation.hpp"

namespace fusion::nav {

namespace {

constexpr double kDeg = M_PI / 180.0;

double wrap(double a) {
  return std::remainder(a, 2 * M_PI);
}

double yawOf(const Quat& q_nb) {
  return eulerFromQuaternion(q_nb).yaw;
}

std::string fmt(const char* f, double a, double b = 0, double c = 0, double d = 0) {
  char buf[256];
  std::snprintf(buf, sizeof buf, f, a, b, c, d);
  return buf;
}

}  // namespace

Alignment::Alignment(const AlignmentConfig& c) : c_(c) {}

void Alignment::setPosition(const wgs84::Geodetic& p) {
  pos_ = p;
}

double Alignment::gravity() const {
  // Before any position: 45 deg latitude (normal gravity varies by 0.05 m/s^2 pole to equator,
  // well inside the gravity-offset bound).
  return wgs84::normalGravity(pos_ ? pos_->lat_rad : 45 * kDeg, pos_ ? pos_->h_m : 0);
}

bool Alignment::addImu(int64_t t, const InertialSample& s) {
  if (done()) return false;
  if (!s.w_ib_b.allFinite() || !s.f_b.allFinite()) return false;
  if (last_imu_t_ >= 0 && t > last_imu_t_) {
    // Rotation over the interval (mean rate, the last still run's mean rate removed: its bias and
    // the Earth's rate), and the specific force's integral in the origin frame.
    const double dt = static_cast<double>(t - last_imu_t_) * 1e-9;
    const Vec3 w = 0.5 * (prev_.w_ib_b + s.w_ib_b) - (have_still_ ? still_w_ : Vec3::Zero());
    const Quat dq = quaternionFromRotationVector(w * dt);
    block_rot_ = (block_rot_ * dq).normalized();
    S_ += q_acc_ * (0.5 * (prev_.f_b + s.f_b)) * dt;
    q_acc_ = (q_acc_ * dq).normalized();
  }
  if (block_start_ < 0) block_start_ = t;
  if (static_cast<double>(t - block_start_) * 1e-9 >= c_.block_s) {
    closeBlock();
    if (done()) return true;
    block_start_ = t;
  }
  block_.f += s.f_b;
  block_.w += s.w_ib_b;
  block_.ff += s.f_b.cwiseProduct(s.f_b);
  block_.ww += s.w_ib_b.cwiseProduct(s.w_ib_b);
  ++block_.n;
  last_imu_t_ = t;
  prev_ = s;
  // At rest the alignment comes at the sample that completes still_s, not at its block's end:
  // the still run so far and the open block, if that block is still up to here.
  if (c_.heading_source != HeadingSource::kGnssCourse && block_.n >= 2 && isStill(block_)) {
    const int64_t start = run_start_ >= 0 ? run_start_ : block_start_;
    if (static_cast<double>(t - start) * 1e-9 >= c_.still_s) {
      Sums all = run_;
      all.f += block_.f;
      all.w += block_.w;
      all.m += block_.m;
      all.n += block_.n;
      all.n_mag += block_.n_mag;
      longest_run_s_ = std::max(longest_run_s_, static_cast<double>(t - start) * 1e-9);
      return alignAtRest(all, start, t);
    }
  }
  return false;
}

bool Alignment::isStill(const Sums& b) const {
  const double n = static_cast<double>(b.n);
  const Vec3 mf = b.f / n, mw = b.w / n;
  const double sf = std::sqrt(std::max(0.0, (b.ff / n - mf.cwiseProduct(mf)).sum()));
  const double sw = std::sqrt(std::max(0.0, (b.ww / n - mw.cwiseProduct(mw)).sum()));
  return sf <= c_.still_max_accel_spread_mps2 && sw <= c_.still_max_rate_spread_radps &&
         !block_moving_gnss_ && mw.norm() <= c_.still_max_mean_rate_radps &&
         std::abs(mf.norm() - gravity()) <= c_.still_max_gravity_offset_mps2;
}

void Alignment::closeBlock() {
  Sums b = block_;
  block_ = Sums{};
  if (b.n < 2) return;
  const double n = static_cast<double>(b.n);
  const Vec3 mf = b.f / n, mw = b.w / n;
  const double sf = std::sqrt(std::max(0.0, (b.ff / n - mf.cwiseProduct(mf)).sum()));
  const double sw = std::sqrt(std::max(0.0, (b.ww / n - mw.cwiseProduct(mw)).sum()));
  const bool quiet = sf <= c_.still_max_accel_spread_mps2 && sw <= c_.still_max_rate_spread_radps;
  const bool still = isStill(b);
  block_moving_gnss_ = false;
  if (!still) {
    ++moving_blocks_;
    if (!quiet) ++vibration_blocks_;
    // The body's rotation since the last still block (whose mean tilt and rate are kept).
    carry_ = (carry_ * block_rot_).normalized();
    block_rot_ = Quat::Identity();
    run_ = Sums{};
    run_start_ = -1;
    return;
  }
  ++still_blocks_;
  if (run_start_ < 0) run_start_ = block_start_;
  run_.f += b.f;
  run_.w += b.w;
  run_.ff += b.ff;
  run_.ww += b.ww;
  run_.m += b.m;
  run_.n += b.n;
  run_.n_mag += b.n_mag;
  run_end_ = last_imu_t_;
  // At rest the body has not turned since the run: the carried rotation restarts here, and the
  // run so far is the tilt (and bias) a course alignment starts from.
  carry_ = Quat::Identity();
  block_rot_ = Quat::Identity();
  still_f_ = run_.f / static_cast<double>(run_.n);
  still_w_ = run_.w / static_cast<double>(run_.n);
  still_end_ = run_end_;
  have_still_ = true;
  longest_run_s_ = std::max(longest_run_s_, static_cast<double>(run_end_ - run_start_) * 1e-9);
}

bool Alignment::alignAtRest(const Sums& run, int64_t start, int64_t end) {
  if (!pos_) return false;
  const double n = static_cast<double>(run.n);
  const Vec3 f = run.f / n;
  AlignmentResult r;
  r.t_ns = end;
  r.at_imu_sample = true;
  double heading = c_.given_heading_rad;
  if (c_.heading_source == HeadingSource::kMagnetometer) {
    if (run.n_mag == 0) return false;
    CompassSolution cs;
    if (tiltCompensatedHeading(f, run.m / static_cast<double>(run.n_mag), c_.declination_rad, cs) !=
        Status::kOk)
      return false;
    heading = cs.heading_rad;
    r.mag = cs;
  }
  Quat q;
  if (coarseAlignment(f, heading, &q) != Status::kOk) return false;
  r.state = InsState{*pos_, Vec3::Zero(), q};
  r.gyro_bias = run.w / n - q.toRotationMatrix().transpose() * earthRateNed(pos_->lat_rad);
  r.tilt_sigma_rad = c_.tilt_sigma_rad;
  r.heading_sigma_rad = c_.heading_sigma_rad;
  const EulerZYX e = eulerFromQuaternion(q);
  r.how =
      fmt("at rest after %.1f s still: roll %.2f deg, pitch %.2f deg, heading %.2f deg",
          static_cast<double>(end - start) * 1e-9, e.roll / kDeg, e.pitch / kDeg, heading / kDeg) +
      (r.mag ? " (magnetometer)" : " (given)");
  result_ = r;  // the IMU's own position: a configured or fixed position at rest
  return true;
}

bool Alignment::addMag(int64_t, const Vec3& m_b) {
  if (done() || !m_b.allFinite()) return false;
  seen_mag_ = true;
  block_.m += m_b;
  ++block_.n_mag;
  return false;
}

bool Alignment::addGnss(int64_t t, const wgs84::Geodetic& antenna, const Vec3& v_n,
                        const Mat3& Rv) {
  if (done()) return false;
  if (!std::isfinite(antenna.lat_rad) || !std::isfinite(antenna.lon_rad)) return false;
  seen_fix_ = true;
  if (!pos_) pos_ = antenna;  // within the lever arm; at rest the alignment starts here
  const bool has_v = v_n.allFinite() && Rv.allFinite();
  if (!has_v) return false;
  const double speed = v_n.head<2>().norm();
  fastest_fix_mps_ = std::max(fastest_fix_mps_, speed);
  if (speed > c_.moving_speed_mps) block_moving_gnss_ = true;
  const double var_h = std::max(0.0, 0.5 * (Rv(0, 0) + Rv(1, 1)));
  const Quat q_now = (q_acc_).normalized();
  fixes_.push_back(Fix{t, v_n, var_h, S_, q_now});
  while (fixes_.size() > 2 &&
         static_cast<double>(t - fixes_[1].t) * 1e-9 >= std::max(c_.block_s, 0.5))
    fixes_.pop_front();
  if (c_.heading_source == HeadingSource::kGnssCourse && speed >= c_.course_speed_mps &&
      last_imu_t_ >= 0)
    return alignOnCourse(t, antenna, v_n, var_h);
  return false;
}

bool Alignment::alignOnCourse(int64_t t, const wgs84::Geodetic& antenna, const Vec3& v_n,
                              double var_h) {
  const double course = std::atan2(v_n.y(), v_n.x());
  const double speed = v_n.head<2>().norm();
  // Candidate (a): the last still run's tilt, carried by the gyros.
  double best_sigma = INFINITY;
  Quat best = Quat::Identity();
  std::string how;
  if (have_still_) {
    Quat q0;
    if (coarseAlignment(still_f_, 0.0, &q0) == Status::kOk) {
      const Quat q_rel = (q0 * carry_ * block_rot_).normalized();  // heading still unknown
      const Quat q = (Quat(Eigen::AngleAxisd(wrap(course - yawOf(q_rel)), Vec3::UnitZ())) * q_rel)
                         .normalized();
      const double age = std::max(0.0, static_cast<double>(t - still_end_) * 1e-9);
      best_sigma = std::hypot(c_.tilt_sigma_rad, c_.carried_tilt_growth_radps * age);
      best = q;
      how = fmt("tilt from the still run ended %.1f s before, carried by the gyros", age);
    }
  }
  // Candidate (b): TRIAD in motion over the last interval between fixes: the mean specific force
  // (in the body at t) against the GNSS acceleration, and the body's forward axis along v.
  if (fixes_.size() >= 2) {
    const Fix& a = fixes_.front();
    const Fix& b = fixes_.back();
    const double T = static_cast<double>(b.t - a.t) * 1e-9;
    if (T >= 0.2) {
      const Vec3 f_b = (b.q.conjugate() * (b.S - a.S)) / T;
      const Vec3 f_n = (b.v - a.v) / T - wgs84::gravityNed(antenna.lat_rad, antenna.h_m);
      const Vec3 fwd_n = v_n.normalized();
      const Vec3 t1n = f_n.normalized(), t1b = f_b.normalized();
      const Vec3 t2n = t1n.cross(fwd_n), t2b = t1b.cross(Vec3::UnitX());
      if (f_b.norm() > 1.0 && t2n.norm() > 0.5 && t2b.norm() > 0.5) {
        Mat3 Mn, Mb;
        Mn << t1n, t2n.normalized(), t1n.cross(t2n.normalized());
        Mb << t1b, t2b.normalized(), t1b.cross(t2b.normalized());
        Quat q(Mn * Mb.transpose());
        q.normalize();
        // Its heading is the course; its tilt as good as the GNSS acceleration (and the
        // vibration left in the mean force).
        const Quat qc =
            (Quat(Eigen::AngleAxisd(wrap(course - yawOf(q)), Vec3::UnitZ())) * q).normalized();
        const double sa = std::sqrt(a.var_h + b.var_h) / T;
        const double sigma = std::hypot(c_.tilt_sigma_rad, sa / gravity());
        if (sigma < best_sigma) {
          best_sigma = sigma;
          best = qc;
          how = fmt("tilt in motion from the GNSS acceleration over %.2f s", T);
        }
      }
    }
  }
  if (!std::isfinite(best_sigma)) return false;
  AlignmentResult r;
  r.t_ns = t;
  r.at_imu_sample = false;
  r.state.q_nb = best;
  r.state.v_n = v_n;
  r.tilt_sigma_rad = best_sigma;
  r.heading_sigma_rad = std::max(c_.heading_sigma_rad, std::sqrt(var_h) / speed);
  if (have_still_) {
    // The still run's mean rate was its bias plus the Earth's rate in that run's body frame.
    const Quat q_n_b0 = (best * (carry_ * block_rot_).conjugate()).normalized();
    r.gyro_bias = still_w_ - q_n_b0.toRotationMatrix().transpose() * earthRateNed(antenna.lat_rad);
  }
  const EulerZYX e = eulerFromQuaternion(best);
  r.how = fmt("on the GNSS course at %.2f m/s: heading %.2f deg (sigma %.2f deg), roll %.2f deg",
              speed, course / kDeg, r.heading_sigma_rad / kDeg, e.roll / kDeg) +
          fmt(", pitch %.2f deg (sigma %.2f deg); ", e.pitch / kDeg, best_sigma / kDeg) + how;
  finish(r, antenna);
  return true;
}

void Alignment::finish(AlignmentResult r, const wgs84::Geodetic& antenna) {
  // The antenna's fix, moved to the IMU by the lever arm now that the attitude is known.
  r.state.pos = wgs84::nedToGeodetic(-(r.state.q_nb * c_.lever_arm_b), antenna);
  result_ = r;
}

std::string Alignment::whyNot() const {
  if (done()) return "aligned";
  if (last_imu_t_ < 0) return "no IMU sample yet";
  const std::string limits =
      fmt("still_max_mean_rate_radps %g, still_max_gravity_offset_mps2 %g, spreads %g m/s^2 and %g "
          "rad/s",
          c_.still_max_mean_rate_radps, c_.still_max_gravity_offset_mps2,
          c_.still_max_accel_spread_mps2, c_.still_max_rate_spread_radps);
  if (c_.heading_source == HeadingSource::kGnssCourse) {
    if (!seen_fix_) return "heading_source gnss_course: no GNSS fix with velocity yet";
    return fmt("heading_source gnss_course: no fix at course_speed_mps %g yet (fastest %.2f m/s)",
               c_.course_speed_mps, fastest_fix_mps_);
  }
  if (longest_run_s_ < c_.still_s) {
    return fmt("longest still run %.1f s of the %.1f s alignment_s needs (%g of %g blocks "
               "moving",
               longest_run_s_, c_.still_s, static_cast<double>(moving_blocks_),
               static_cast<double>(moving_blocks_ + still_blocks_)) +
           fmt(", %g by vibration; ", static_cast<double>(vibration_blocks_)) + limits +
           (fastest_fix_mps_ > c_.moving_speed_mps
                ? fmt(", GNSS moving above moving_speed_mps %g", c_.moving_speed_mps)
                : std::string()) +
           ")";
  }
  if (!pos_) return "still long enough, waiting for a first GNSS fix (or initial_position)";
  if (c_.heading_source == HeadingSource::kMagnetometer && !seen_mag_)
    return "still long enough, waiting for the magnetometer (heading_source mag)";
  return "the coarse alignment failed (no gravity in the mean specific force, or a horizontal "
         "magnetic field too weak?)";
}

}  // namespace fusion::nav
