// `fusion evaluate --truth` with a reference in a world frame of its own (motion capture):
// read, interpolated, and aligned to each estimator (world rotation and offset over a window;
// with --body-align also the rigid body's rotation).
#include "evaluate_detail.hpp"

namespace fusion::app::evaluate_detail {

std::vector<LocalRef> readLocalReference(const std::string& path) {
  CsvReader r(path, {"x_m", "y_m", "z_m", "qw", "qx", "qy", "qz"});
  std::vector<LocalRef> out;
  Row row;
  while (r.next(row)) {
    const auto& v = row.values;
    out.push_back({row.t_ns, Vec3(v[0], v[1], v[2]), Quat(v[3], v[4], v[5], v[6]).normalized()});
  }
  if (out.size() < 3) throw std::runtime_error(path + ": fewer than three reference samples");
  return out;
}

// The reference at t: linear in position, slerp in attitude, between the samples around t.
bool localRefAt(const std::vector<LocalRef>& ref, int64_t t, LocalRef* o) {
  auto it = std::lower_bound(ref.begin(), ref.end(), t,
                             [](const LocalRef& a, int64_t x) { return a.t < x; });
  if (it == ref.end() || (it == ref.begin() && it->t != t)) return false;
  if (it->t == t) {
    *o = *it;
    return true;
  }
  const LocalRef& b = *it;
  const LocalRef& a = *(it - 1);
  const double f = static_cast<double>(t - a.t) / static_cast<double>(b.t - a.t);
  *o = {t, a.p + f * (b.p - a.p), a.q.slerp(f, b.q)};
  return true;
}

// The mean of rotations (quaternions brought onto one hemisphere, averaged, normalized): the
// rotation closest to all of them for small spreads.
Quat meanRotation(const std::vector<Quat>& q) {
  Eigen::Vector4d sum = Eigen::Vector4d::Zero();
  for (const Quat& k : q)
    sum += (k.coeffs().dot(q.front().coeffs()) < 0 ? -1.0 : 1.0) * k.coeffs();
  Quat m;
  m.coeffs() = sum.normalized();
  return m;
}

RotationFit fitRotations(const std::vector<std::pair<Quat, Quat>>& pairs,
                         const std::vector<bool>& in_window, bool body) {
  RotationFit f;
  if (body && pairs.size() > 2) {
    // The body rotation first, from relative motions, which the world rotation does not touch:
    // C_e,i' C_e,j = R_rb' (C_r,i' C_r,j) R_rb, so each relative rotation's vector a_e (estimator
    // body) is R_rb' a_r (reference body): R_rb by SVD over the pairs of epochs 1/50 of the run
    // apart that turned by 2..120 deg by the same angle in both (Kabsch), then the world rotation
    // over the window.
    const std::size_t step = std::max<std::size_t>(1, pairs.size() / 50);
    std::vector<std::pair<Vec3, Vec3>> motions;  // (a_e, a_r)
    for (std::size_t i = 0; i + step < pairs.size(); ++i) {
      const std::size_t j = i + step;
      const Vec3 a_e =
          nav::rotationVectorFromQuaternion(pairs[i].first.conjugate() * pairs[j].first);
      const Vec3 a_r =
          nav::rotationVectorFromQuaternion(pairs[i].second.conjugate() * pairs[j].second);
      const double ang = a_r.norm() * nav::kRadToDeg;
      if (ang < 2 || ang > 120) continue;
      // a rotation's angle is the same in any frame: a pair where the two disagree (one of them
      // wrong, e.g. a reference pulled by a disturbance) says nothing about the frames
      if (std::abs(a_e.norm() - a_r.norm()) * nav::kRadToDeg > std::max(1.0, 0.05 * ang)) continue;
      motions.emplace_back(a_e, a_r);
    }
    // Kabsch, then again without the motions that disagree by more than 3 times the median (a
    // stretch where one of the two is wrong), twice.
    std::vector<bool> use(motions.size(), true);
    for (int pass = 0; pass < 3 && !motions.empty(); ++pass) {
      Eigen::Matrix3d H = Eigen::Matrix3d::Zero();
      for (std::size_t k = 0; k < motions.size(); ++k)
        if (use[k]) H += motions[k].first * motions[k].second.transpose();
      Eigen::JacobiSVD<Eigen::Matrix3d> svd(H, Eigen::ComputeFullU | Eigen::ComputeFullV);
      Eigen::Matrix3d D = Eigen::Matrix3d::Identity();
      D(2, 2) = (svd.matrixV() * svd.matrixU().transpose()).determinant() < 0 ? -1 : 1;
      f.R_rb = Quat(Eigen::Matrix3d(svd.matrixV() * D * svd.matrixU().transpose())).normalized();
      std::vector<double> r(motions.size());
      for (std::size_t k = 0; k < motions.size(); ++k)
        r[k] = (motions[k].second - f.R_rb * motions[k].first).norm();
      std::vector<double> sorted = r;
      std::nth_element(sorted.begin(), sorted.begin() + static_cast<long>(sorted.size() / 2),
                       sorted.end());
      const double limit = std::max(3 * sorted[sorted.size() / 2], 0.2 * nav::kDegToRad);
      for (std::size_t k = 0; k < motions.size(); ++k)
        use[k] = r[k] <= limit;
    }
  }
  // The world rotation over the window, given the body rotation (identity without body_align).
  std::vector<Quat> w;
  for (std::size_t k = 0; k < pairs.size(); ++k)
    if (in_window[k])
      w.push_back(pairs[k].first * f.R_rb.conjugate() * pairs[k].second.conjugate());
  f.R_nw = meanRotation(w);
  double se = 0;
  for (const auto& [e, r] : pairs) {
    se += std::pow(Eigen::AngleAxisd(e * (f.R_nw * r * f.R_rb).conjugate()).angle(), 2);
    f.ref_span_deg =
        std::max(f.ref_span_deg,
                 Eigen::AngleAxisd(pairs.front().second.conjugate() * r).angle() * nav::kRadToDeg);
  }
  f.residual_deg =
      std::sqrt(se / static_cast<double>(std::max<std::size_t>(1, pairs.size()))) * nav::kRadToDeg;
  return f;
}

std::string describeFit(const std::string& name, const RotationFit& f, bool body) {
  const nav::EulerZYX w = nav::eulerFromQuaternion(f.R_nw), b = nav::eulerFromQuaternion(f.R_rb);
  char buf[512];
  if (!body) return "";
  std::snprintf(buf, sizeof buf,
                "reference body -> %s body: roll %.3f pitch %.3f yaw %.3f deg (world: roll %.3f "
                "pitch %.3f yaw %.3f deg), from every shared epoch, residual RMS %.3f deg%s\n",
                name.c_str(), b.roll * nav::kRadToDeg, b.pitch * nav::kRadToDeg,
                b.yaw * nav::kRadToDeg, w.roll * nav::kRadToDeg, w.pitch * nav::kRadToDeg,
                w.yaw * nav::kRadToDeg, f.residual_deg,
                f.ref_span_deg < 30 ? "; WARNING: the reference turns by less than 30 deg in all, "
                                      "so the body and world rotations are hardly separable"
                                    : "");
  return buf;
}

// The reference as a geodetic truth for one estimator: its world frame rotated and moved onto
// the estimator's NED (origin: the estimator's first epoch in the window) by the mean over the
// window of C_nb(est) C_wb(ref)' and of the position difference. Velocity: central differences.
std::vector<Truth> alignReference(const std::vector<LocalRef>& ref, const fs::path& nav_csv,
                                  const TruthSource& ts, std::string* report) {
  struct Est {
    int64_t t;
    nav::wgs84::Geodetic p;
    Quat q;
  };
  std::vector<Est> est;
  {
    runlog::NavReader r(nav_csv.string(), runlog::NavNeeds::kPose);
    runlog::NavRecord row;
    while (r.next(row)) {
      if (!std::isfinite(row.lat_deg)) continue;
      est.push_back(
          {row.t_ns, nav::wgs84::fromDegrees(row.lat_deg, row.lon_deg, row.alt_m), row.attitude()});
    }
  }
  auto refAt = [&](int64_t t, LocalRef* o) { return localRefAt(ref, t, o); };
  // The window, from the first shared epoch.
  int64_t t0 = -1;
  for (const auto& e : est) {
    LocalRef r;
    if (refAt(e.t, &r)) {
      t0 = e.t;
      break;
    }
  }
  if (t0 < 0) throw std::runtime_error(nav_csv.string() + ": no epoch inside the reference's span");
  const double from = std::isfinite(ts.align_from_s) ? ts.align_from_s : 0.0;
  const double to = std::isfinite(ts.align_to_s) ? ts.align_to_s : from + 10.0;
  const int64_t a_ns = t0 + std::llround(from * 1e9), b_ns = t0 + std::llround(to * 1e9);
  std::vector<std::pair<Est, LocalRef>> win;
  for (const auto& e : est) {
    LocalRef r;
    if (e.t >= a_ns && e.t <= b_ns && refAt(e.t, &r)) win.emplace_back(e, r);
  }
  if (win.size() < 2)
    throw std::runtime_error(nav_csv.string() + ": fewer than two epochs in the alignment window " +
                             std::to_string(from) + ".." + std::to_string(to) + " s (see --align)");
  // Rotation world -> NED: the mean of the per-epoch rotations over the window; with
  // body_align, also the reference body -> estimator body rotation over every shared epoch.
  std::vector<std::pair<Quat, Quat>> pairs;
  std::vector<bool> in_window;
  for (const auto& e : est) {
    LocalRef r;
    if (!refAt(e.t, &r)) continue;
    pairs.emplace_back(e.q, r.q);
    in_window.push_back(e.t >= a_ns && e.t <= b_ns);
  }
  const RotationFit fit = fitRotations(pairs, in_window, ts.body_align);
  const Quat R_nw = fit.R_nw, R_rb = fit.R_rb;
  const nav::wgs84::Geodetic origin = win.front().first.p;
  Vec3 d = Vec3::Zero();
  for (const auto& [e, r] : win)
    d += nav::wgs84::geodeticToNed(e.p, origin) - R_nw * r.p;
  d /= static_cast<double>(win.size());
  double se_p = 0, se_a = 0;
  for (const auto& [e, r] : win) {
    se_p += (nav::wgs84::geodeticToNed(e.p, origin) - (R_nw * r.p + d)).squaredNorm();
    se_a += std::pow(Eigen::AngleAxisd(e.q * (R_nw * r.q * R_rb).conjugate()).angle(), 2);
  }
  const nav::EulerZYX eu = nav::eulerFromQuaternion(R_nw);
  char buf[512];
  std::snprintf(buf, sizeof buf,
                "world frame -> NED for %s: roll %.3f pitch %.3f yaw %.3f deg, offset [%.3f, %.3f, "
                "%.3f] m, from %zu epochs in %.1f..%.1f s (residual RMS %.3f m, %.3f deg)\n",
                nav_csv.stem().string().substr(4).c_str(), eu.roll * nav::kRadToDeg,
                eu.pitch * nav::kRadToDeg, eu.yaw * nav::kRadToDeg, d.x(), d.y(), d.z(), win.size(),
                from, to, std::sqrt(se_p / static_cast<double>(win.size())),
                std::sqrt(se_a / static_cast<double>(win.size())) * nav::kRadToDeg);
  *report += buf;
  *report += describeFit(nav_csv.stem().string().substr(4), fit, ts.body_align);
  std::vector<Truth> out;
  out.reserve(ref.size());
  for (std::size_t i = 0; i < ref.size(); ++i) {
    const std::size_t a = i == 0 ? 0 : i - 1, b = i + 1 < ref.size() ? i + 1 : i;
    const double dt = static_cast<double>(ref[b].t - ref[a].t) * 1e-9;
    const Vec3 v_w = dt > 0 ? Vec3((ref[b].p - ref[a].p) / dt) : Vec3::Zero();
    Truth t;
    t.t_ns = ref[i].t;
    t.pos = nav::wgs84::nedToGeodetic(R_nw * ref[i].p + d, origin);
    t.vel_ned_mps = R_nw * v_w;
    t.q_nb = (R_nw * ref[i].q * R_rb).normalized();
    out.push_back(t);
  }
  return out;
}

}  // namespace fusion::app::evaluate_detail
