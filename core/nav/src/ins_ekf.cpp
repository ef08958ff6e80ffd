#include "fusion/nav/ins_ekf.hpp"

#include <algorithm>
#include <cmath>

#include "fusion/estimation/consistency.hpp"
#include "fusion/nav/compass.hpp"

namespace fusion::nav {

namespace {
constexpr int kP = error_state::kPosition, kV = error_state::kVelocity, kA = error_state::kAttitude,
              kG = error_state::kGyroBias, kB = error_state::kAccelBias;
enum Kind { kPosition = 0, kVelocity = 1, kHeading = 2, kNonHolonomic = 3, kRange = 4 };

// A * M for the sparse error dynamics A = F dt (its eight non-zero 3x3 blocks) and any 15-row M.
template <class M>
M errorDynamicsTimes(const M& X, double dt, const Mat3& Avv, const Mat3& Ava, const Mat3& Avb,
                     const Mat3& Aaa, double ag, double ab) {
  M AM(X.rows(), X.cols());
  AM.template middleRows<3>(kP) = dt * X.template middleRows<3>(kV);
  AM.template middleRows<3>(kV) = Avv * X.template middleRows<3>(kV) +
                                  Ava * X.template middleRows<3>(kA) +
                                  Avb * X.template middleRows<3>(kB);
  AM.template middleRows<3>(kA) =
      Aaa * X.template middleRows<3>(kA) + Avb * X.template middleRows<3>(kG);
  AM.template middleRows<3>(kG) = ag * X.template middleRows<3>(kG);
  AM.template middleRows<3>(kB) = ab * X.template middleRows<3>(kB);
  return AM;
}
}  // namespace

InsEkf::InsEkf(const InsEkfConfig& c) : c_(c) {
  if (!(c_.beta > 0 && c_.beta <= 1))
    throw estimation::ConfigError("beta", "must be in (0, 1]", std::to_string(c_.beta));
  if (!(c_.gate_probability > 0 && c_.gate_probability <= 1))
    throw estimation::ConfigError("gate_probability", "must be in (0, 1]",
                                  std::to_string(c_.gate_probability));
  for (int dof = 1; dof <= 3; ++dof)  // (gate_[2] serves the 2-dof constraint)
    gate_[dof] = c_.gate_probability >= 1 ? estimation::kNoGate
                                          : estimation::chiSquareQuantile(c_.gate_probability, dof);
}

void InsEkf::initialize(const InsState& state, const Vec3& bg, const Vec3& ba) {
  initialize(state, bg, ba, c_.initial);
}

void InsEkf::initialize(const InsState& state, const Vec3& bg, const Vec3& ba,
                        const InsInitialSigma& i) {
  s_ = state;
  bg_ = bg;
  ba_ = ba;
  Vec<N> sd;
  sd << Vec3::Constant(i.position_m), Vec3::Constant(i.velocity_mps), i.tilt_rad, i.tilt_rad,
      i.heading_rad, Vec3::Constant(i.gyro_bias_radps), Vec3::Constant(i.accel_bias_mps2);
  P_ = (sd.array().square() / c_.beta).matrix().asDiagonal();
  initialized_ = true;
}

Status InsEkf::reset(const InsState& state, const Vec3& bg, const Vec3& ba, const Cov& P) {
  if (!P.allFinite()) return Status::kNonFinite;
  Eigen::LLT<Cov> llt(P);
  if (llt.info() != Eigen::Success) return Status::kNotPositiveDefinite;
  s_ = state;
  bg_ = bg;
  ba_ = ba;
  P_ = 0.5 * (P + P.transpose());
  P_xc_.setZero();  // the master's state says nothing about this receiver's clock
  initialized_ = true;
  return Status::kOk;
}

void InsEkf::setReceiverClock(double bias_m, double drift_mps, double bias_sigma_m,
                              double drift_sigma_mps, const ReceiverClockNoise& noise) {
  clock_on_ = true;
  clk_ << bias_m, drift_mps;
  P_cc_.setZero();
  P_cc_(0, 0) = bias_sigma_m * bias_sigma_m;
  P_cc_(1, 1) = drift_sigma_mps * drift_sigma_mps;
  P_xc_.setZero();
  clock_noise_ = noise;
  clock_sigma_[0] = bias_sigma_m;
  clock_sigma_[1] = drift_sigma_mps;
}

MeasurementResult InsEkf::updateWithReceiverClock(double y, const Vec<N>& h, const Vec<2>& hc,
                                                  double r, bool reacquire) {
  MeasurementResult res;
  res.dof = 1;
  if (!initialized_ || !clock_on_) {
    res.status = Status::kNotInitialized;
    return res;
  }
  constexpr int J = N + 2;
  Mat<J, J> Pj;
  Pj.topLeftCorner<N, N>() = P_;
  Pj.topRightCorner<N, 2>() = P_xc_;
  Pj.bottomLeftCorner<2, N>() = P_xc_.transpose();
  Pj.bottomRightCorner<2, 2>() = P_cc_;
  Mat<1, J> H;
  H.leftCols<N>() = h.transpose();
  H.rightCols<2>() = hc.transpose();
  Vec<1> yv;
  yv << y;
  Mat<1, 1> R;
  R << r;
  const bool force = rejections_[kRange] >= c_.max_consecutive_rejections;
  if (force) {
    openUp(kPosition, std::abs(y));
    Pj.topLeftCorner<N, N>() = P_;
    Pj.topRightCorner<N, 2>().setZero();
    Pj.bottomLeftCorner<2, N>().setZero();
    Pj.bottomRightCorner<2, 2>().setZero();
    Pj(N, N) = std::max(clock_sigma_[0] * clock_sigma_[0], y * y);
    Pj(N + 1, N + 1) = clock_sigma_[1] * clock_sigma_[1];
  }
  Vec<J> dx = Vec<J>::Zero();
  estimation::UpdateReport<1> rep;
  res.status = estimation::josephUpdate<J, 1>(dx, Pj, yv, H, R,
                                              force ? estimation::kNoGate : gate_[1], &rep);
  res.nis = rep.nis;
  if (res.status == Status::kRejectedByGate && reacquire) {
    const double lambda = std::max(1.0, rep.nis);
    Pj *= lambda;
    ++fadings_;
    res.status = estimation::josephUpdate<J, 1>(dx, Pj, yv, H, R, estimation::kNoGate, &rep);
    res.faded = lambda;
  }
  if (res.status == Status::kRejectedByGate) {
    ++rejections_[kRange];
    return res;
  }
  if (res.status != Status::kOk) return res;
  P_ = Pj.topLeftCorner<N, N>();
  P_xc_ = Pj.topRightCorner<N, 2>();
  P_cc_ = Pj.bottomRightCorner<2, 2>();
  inject(dx.head<N>());
  clk_ += dx.tail<2>();
  res.accepted = true;
  res.reset = force;
  rejections_[kRange] = 0;
  return res;
}

InsEkf::Cov InsEkf::takeTransition() {
  const Cov phi = phi_;
  phi_.setIdentity();
  track_transition_ = true;
  return phi;
}

Status InsEkf::bridgeGap(const InertialSample& held, double gap_s, double accel_std,
                         double rate_std) {
  if (!initialized_) return Status::kNotInitialized;
  if (!(gap_s > 0) || !std::isfinite(gap_s) || !(accel_std >= 0) || !(rate_std >= 0))
    return Status::kOutOfOrder;
  const int steps = static_cast<int>(std::ceil(gap_s / 0.01));
  for (int k = 0; k < steps; ++k)
    if (const Status st = predict(held, held, gap_s / steps); st != Status::kOk) return st;
  return addUnmeasuredMotion(gap_s, accel_std, rate_std);
}

Status InsEkf::addUnmeasuredMotion(double gap_s, double accel_std, double rate_std) {
  if (!initialized_) return Status::kNotInitialized;
  if (!(gap_s > 0) || !std::isfinite(gap_s) || !(accel_std >= 0) || !(rate_std >= 0))
    return Status::kOutOfOrder;
  const double T = gap_s, a2 = accel_std * accel_std;
  for (int i = 0; i < 3; ++i) {
    P_(kP + i, kP + i) += a2 * T * T * T * T / 4;
    P_(kV + i, kV + i) += a2 * T * T;
    P_(kP + i, kV + i) += a2 * T * T * T / 2;
    P_(kV + i, kP + i) += a2 * T * T * T / 2;
    P_(kA + i, kA + i) += rate_std * rate_std * T * T;
  }
  return Status::kOk;
}

Status InsEkf::predict(const InertialSample& a, const InertialSample& b, double dt) {
  if (!initialized_) return Status::kNotInitialized;
  if (!(dt > 0) || !std::isfinite(dt)) return Status::kOutOfOrder;
  if (!a.w_ib_b.allFinite() || !a.f_b.allFinite() || !b.w_ib_b.allFinite() || !b.f_b.allFinite())
    return Status::kNonFinite;
  const InertialSample ca{a.w_ib_b - bg_, a.f_b - ba_}, cb{b.w_ib_b - bg_, b.f_b - ba_};
  // Error dynamics at the start of the step, as the 3x3 blocks of A = F dt (F is sparse:
  // eight non-zero blocks), and P <- (I + A) P (I + A)' + Qd computed block by block: about a
  // fifth of the dense 15x15 products.
  const Mat3 C = s_.q_nb.toRotationMatrix();
  const Vec3 f_n = C * (0.5 * (ca.f_b + cb.f_b));
  const Vec3 w_ie = earthRateNed(s_.pos.lat_rad);
  const Vec3 w_en = transportRateNed(s_.pos, s_.v_n);
  const auto& n = c_.noise;
  const Mat3 Avv = -skew(2.0 * w_ie + w_en) * dt;
  const Mat3 Ava = -skew(f_n) * dt;
  const Mat3 Avb = -C * dt;  // velocity <- accelerometer bias; attitude <- gyro bias the same
  const Mat3 Aaa = -skew(w_ie + w_en) * dt;
  const double ag = n.gyro_bias_tau_s > 0 ? -dt / n.gyro_bias_tau_s : 0.0;
  const double ab = n.accel_bias_tau_s > 0 ? -dt / n.accel_bias_tau_s : 0.0;
  // A * M for any 15-row M, row block by row block.
  auto timesA = [&](const auto& M) {
    return errorDynamicsTimes(M, dt, Avv, Ava, Avb, Aaa, ag, ab);
  };
  const Cov AP = timesA(P_);
  // APA' = (AP) A', column block by column block (A' column block j = A row block j).
  Mat<N, N> APAt;
  APAt.middleCols<3>(kP) = dt * AP.middleCols<3>(kV);
  APAt.middleCols<3>(kV) = AP.middleCols<3>(kV) * Avv.transpose() +
                           AP.middleCols<3>(kA) * Ava.transpose() +
                           AP.middleCols<3>(kB) * Avb.transpose();
  APAt.middleCols<3>(kA) =
      AP.middleCols<3>(kA) * Aaa.transpose() + AP.middleCols<3>(kG) * Avb.transpose();
  APAt.middleCols<3>(kG) = ag * AP.middleCols<3>(kG);
  APAt.middleCols<3>(kB) = ab * AP.middleCols<3>(kB);
  Cov next = P_;
  next += AP;
  next += AP.transpose();
  next += APAt;
  // Continuous white noise on velocity, attitude, biases (diagonal), times 1/beta.
  const double qa = n.accel_noise_density * n.accel_noise_density;
  const double qg = n.gyro_noise_density * n.gyro_noise_density;
  double qbg = n.gyro_bias_random_walk * n.gyro_bias_random_walk;
  double qba = n.accel_bias_random_walk * n.accel_bias_random_walk;
  if (n.gyro_bias_tau_s > 0) qbg += 2 * n.gyro_bias_sigma * n.gyro_bias_sigma / n.gyro_bias_tau_s;
  if (n.accel_bias_tau_s > 0)
    qba += 2 * n.accel_bias_sigma * n.accel_bias_sigma / n.accel_bias_tau_s;
  const double k = dt / c_.beta;
  for (int i = 0; i < 3; ++i) {
    next(kV + i, kV + i) += qa * k;
    next(kA + i, kA + i) += qg * k;
    next(kG + i, kG + i) += qbg * k;
    next(kB + i, kB + i) += qba * k;
    // Position picks up the velocity noise over the step (higher-order terms of G Q G').
    next(kP + i, kP + i) += qa * k * dt * dt / 3.0;
    next(kP + i, kV + i) += qa * k * dt / 2.0;
    next(kV + i, kP + i) += qa * k * dt / 2.0;
  }
  if (!std::isfinite(next.sum())) return Status::kNonFinite;
  P_ = 0.5 * (next + next.transpose());
  if (track_transition_) phi_ += timesA(phi_);  // Phi <- (I + A) Phi
  if (clock_on_) {
    // Clock: x_c <- Phi_c x_c, Phi_c = [1 dt; 0 1]; P_cc <- Phi_c P_cc Phi_c' + Q_c; the
    // cross-covariance P_xc <- (I + A) P_xc Phi_c' (the 15's and the clock's noises are
    // independent).
    Mat<2, 2> Pc;
    Pc << 1.0, dt, 0.0, 1.0;
    const double sp = clock_noise_.phase_psd_m2ps / c_.beta;
    const double sf = clock_noise_.frequency_psd_m2ps3 / c_.beta;
    Mat<2, 2> Qc;
    Qc << sp * dt + sf * dt * dt * dt / 3.0, sf * dt * dt / 2.0, sf * dt * dt / 2.0, sf * dt;
    clk_ = Pc * clk_;
    P_cc_ = Pc * P_cc_ * Pc.transpose() + Qc;
    P_cc_ = (0.5 * (P_cc_ + P_cc_.transpose())).eval();
    const Mat<N, 2> AX = timesA(P_xc_);
    P_xc_ = (P_xc_ + AX) * Pc.transpose();
  }
  strapdownStep(s_, ca, cb, dt);
  w_ib_b_ = cb.w_ib_b;
  return Status::kOk;
}

template <int M>
MeasurementResult InsEkf::update(const Vec<M>& y, const Mat<M, N>& H, const Mat<M, M>& R,
                                 int kind) {
  MeasurementResult r;
  r.dof = M;
  if (!initialized_) {
    r.status = Status::kNotInitialized;
    return r;
  }
  Vec<N> dx = Vec<N>::Zero();
  estimation::UpdateReport<M> rep;
  const bool force = rejections_[kind] >= (kind == kHeading ? c_.heading_rejections_to_reset
                                                            : c_.max_consecutive_rejections);
  if (force) openUp(kind, y.norm());  // the reset rule: forget what the rejections contradict
  r.status =
      estimation::josephUpdate<N, M>(dx, P_, y, H, R, force ? estimation::kNoGate : gate_[M], &rep);
  r.nis = rep.nis;
  if (r.status == Status::kRejectedByGate && kind == kPosition && reacquiring_) {
    // Re-acquisition after an outage: the dead-reckoned covariance was too small for the drift.
    // It is scaled as a whole (correlations kept, so the position innovation also corrects the
    // heading and velocity that caused the drift) until the innovation is typical (NIS = dof),
    // and the fix is taken.
    const double lambda = std::max(1.0, rep.nis / M);
    P_ *= lambda;
    ++fadings_;
    r.status = estimation::josephUpdate<N, M>(dx, P_, y, H, R, estimation::kNoGate, &rep);
    r.faded = lambda;
  }
  if (kind == kPosition) reacquiring_ = false;
  if (r.status == Status::kRejectedByGate) {
    ++rejections_[kind];
    return r;
  }
  if (r.status != Status::kOk) return r;
  r.accepted = true;
  r.reset = force;
  inject(dx);
  rejections_[kind] = 0;
  return r;
}

void InsEkf::inject(const Vec<N>& dx) {
  s_.pos = wgs84::nedToGeodetic(dx.segment<3>(kP), s_.pos);
  s_.v_n += dx.segment<3>(kV);
  s_.q_nb = (quaternionFromRotationVector(dx.segment<3>(kA)) * s_.q_nb).normalized();
  bg_ += dx.segment<3>(kG);
  ba_ += dx.segment<3>(kB);
}

// The reset rule: before the forced update, the affected states get their initial covariance
// back (uncorrelated), so the update moves them onto the measurement's level.
void InsEkf::openUp(int kind, double innovation_norm) {
  const auto& i = c_.initial;
  auto inflate = [&](int at, int n, double sd) {
    for (int k = at; k < at + n; ++k) {
      P_.row(k).setZero();
      P_.col(k).setZero();
      P_(k, k) = sd * sd / c_.beta;
    }
  };
  // At least the size of the innovation, so the forced update lands on the measurement.
  if (kind == kPosition) {
    inflate(kP, 3, std::max(i.position_m, innovation_norm));
    inflate(kV, 3, i.velocity_mps);
  } else if (kind == kVelocity) {
    inflate(kV, 3, std::max(i.velocity_mps, innovation_norm));
  } else if (kind == kHeading) {
    inflate(kA + 2, 1, std::max(i.heading_rad, innovation_norm));
  } else {
    inflate(kV, 3, std::max(i.velocity_mps, innovation_norm));
  }
}

MeasurementResult InsEkf::updatePosition(const wgs84::Geodetic& antenna, const Mat<3, 3>& R) {
  const Mat3 C = s_.q_nb.toRotationMatrix();
  const Vec3 lever_n = C * c_.lever_arm_b;
  const Vec3 y = wgs84::geodeticToNed(antenna, s_.pos) - lever_n;
  Mat<3, N> H = Mat<3, N>::Zero();
  H.block<3, 3>(0, kP).setIdentity();
  H.block<3, 3>(0, kA) = -skew(lever_n);
  return update<3>(y, H, R, kPosition);
}

MeasurementResult InsEkf::updateVelocity(const Vec3& v_n, const Mat<3, 3>& R) {
  // The antenna moves with the body's rotation: v_ant = v + C (w_nb x l).
  const Mat3 C = s_.q_nb.toRotationMatrix();
  const Vec3 w_nb =
      w_ib_b_ - C.transpose() * (earthRateNed(s_.pos.lat_rad) + transportRateNed(s_.pos, s_.v_n));
  const Vec3 lever_v = C * w_nb.cross(c_.lever_arm_b);
  Mat<3, N> H = Mat<3, N>::Zero();
  H.block<3, 3>(0, kV).setIdentity();
  H.block<3, 3>(0, kA) = -skew(lever_v);
  return update<3>(v_n - s_.v_n - lever_v, H, R, kVelocity);
}

MeasurementResult InsEkf::updateHeading(double heading, double variance) {
  const EulerZYX e = eulerFromQuaternion(s_.q_nb);
  Vec<1> y;
  y(0) = wrapAngle(heading - e.yaw);
  // d yaw / d psi for C = (I + [psi x]) C_hat: yaw = atan2(C21, C11) (Groves eq. 16.37 has the
  // opposite sign, for his error convention; checked numerically in test_ins_ekf).
  Mat<1, N> H = Mat<1, N>::Zero();
  H(0, kA) = std::cos(e.yaw) * std::tan(e.pitch);
  H(0, kA + 1) = std::sin(e.yaw) * std::tan(e.pitch);
  H(0, kA + 2) = 1.0;
  Mat<1, 1> R;
  R(0, 0) = variance;
  return update<1>(y, H, R, kHeading);
}

MeasurementResult InsEkf::updateMagneticHeading(double heading, double variance,
                                                const Vec3& field_n) {
  const EulerZYX e = eulerFromQuaternion(s_.q_nb);
  const double h2 = field_n.head<2>().squaredNorm();
  if (!(h2 > 1e-12 * field_n.squaredNorm()) || !field_n.allFinite()) {
    MeasurementResult r;
    r.status = Status::kRankDeficient;
    return r;
  }
  Vec<1> y;
  y(0) = wrapAngle(heading - e.yaw);
  // The heading was levelled with this filter's own tilt, so the tilt error leaks into it
  // through the vertical field: with m_b = C_nb' m_n and C_nb = (I + [psi x]) C_hat, the
  // levelled field is R_z(yaw)' (m_n + m_n x psi), so h - yaw = psi_d - c' psi_ne with
  // c = B_d (B_n, B_e) / B_h^2 (tan(inclination) ~ 2 at 63 deg; checked numerically in
  // test_ins_ekf). That is the Jacobian: the filter knows that a heading from its own tilt
  // carries its tilt error, so successive samples do not average a common tilt error away.
  // c must come from a reference field, not from the sample: the sample's noise moves c and
  // the innovation together, and the product K y then has a non-zero mean (the noise squared)
  // that drove a magnetometer-only filter's tilt off by several degrees in seconds.
  const Eigen::Vector2d c = field_n.z() * field_n.head<2>() / h2;
  Mat<1, N> H = Mat<1, N>::Zero();
  H(0, kA) = -c.x();
  H(0, kA + 1) = -c.y();
  H(0, kA + 2) = 1.0;
  Mat<1, 1> R;
  R(0, 0) = variance;
  return update<1>(y, H, R, kHeading);
}

MeasurementResult InsEkf::updateNonHolonomic(double sigma) {
  return updateNonHolonomic(sigma, sigma);
}

MeasurementResult InsEkf::updateNonHolonomic(double lateral_sigma, double vertical_sigma) {
  // v_b = C_bn v_n with C_nb = (I + [psi x]) C_hat: v_b = C_hat' v_hat + C_hat' dv + C_hat' [v x]
  // psi.
  const Mat3 Ct = s_.q_nb.toRotationMatrix().transpose();
  const Vec3 v_b = Ct * s_.v_n;
  const Mat3 Hv = Ct, Hpsi = Ct * skew(s_.v_n);
  Mat<2, N> H = Mat<2, N>::Zero();
  H.block<2, 3>(0, kV) = Hv.bottomRows<2>();
  H.block<2, 3>(0, kA) = Hpsi.bottomRows<2>();
  Vec<2> y(-v_b.y(), -v_b.z());
  Mat<2, 2> R = Mat<2, 2>::Zero();
  R(0, 0) = lateral_sigma * lateral_sigma;
  R(1, 1) = vertical_sigma * vertical_sigma;
  return update<2>(y, H, R, kNonHolonomic);
}

Status coarseAlignment(const Vec3& mean_f_b, double heading_rad, Quat* q_nb) {
  Tilt t;
  const Status st = tiltFromAccelerometer(mean_f_b, t, 1.0);
  if (st != Status::kOk) return st;
  *q_nb = quaternionFromEuler(EulerZYX{heading_rad, t.pitch_rad, t.roll_rad});
  return Status::kOk;
}

}  // namespace fusion::nav
