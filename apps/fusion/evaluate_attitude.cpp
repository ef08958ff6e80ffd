// `fusion evaluate`: an attitude estimator (ahrs, compass) against the truth's attitude.
#include "evaluate_detail.hpp"

namespace fusion::app::evaluate_detail {

AttitudeStats scoreAttitude(const fs::path& csv, const std::vector<Truth>* truth,
                            const std::vector<LocalRef>* local, const TruthSource& ts,
                            double skip_s, std::string* report) {
  AttitudeStats s;
  s.name = csv.stem().string().substr(8);
  struct Est {
    int64_t t;
    Quat q;
    double std_h, std_t;
  };
  std::vector<Est> est;
  {
    CsvReader r(csv.string(), {"heading_rad", "roll_rad", "pitch_rad"},
                {"std_heading_rad", "std_tilt_rad"});
    Row row;
    while (r.next(row)) {
      const auto& v = row.values;
      if (!std::isfinite(v[0]) || !std::isfinite(v[1]) || !std::isfinite(v[2])) continue;
      est.push_back(
          {row.t_ns, nav::quaternionFromEuler(nav::EulerZYX{v[0], v[2], v[1]}), v[3], v[4]});
    }
  }
  // The truth's attitude at t: a geodetic truth's, or the reference's through the fitted rotations.
  std::vector<std::pair<int64_t, Quat>> ref_q;
  RotationFit fit;
  const auto refAt = [&](int64_t t, Quat* q) {
    if (truth) {
      Truth x;
      if (!truthAt(*truth, t, &x)) return false;
      *q = x.q_nb;
      return true;
    }
    LocalRef r;
    if (!localRefAt(*local, t, &r)) return false;
    *q = r.q;
    return true;
  };
  if (local) {
    std::vector<std::pair<Quat, Quat>> pairs;
    std::vector<bool> in_window;
    int64_t t0 = -1;
    const double from = std::isfinite(ts.align_from_s) ? ts.align_from_s : 0.0;
    const double to = std::isfinite(ts.align_to_s) ? ts.align_to_s : from + 10.0;
    int n_window = 0;
    for (const Est& e : est) {
      Quat q;
      if (!refAt(e.t, &q)) continue;
      if (t0 < 0) t0 = e.t;
      const double since = static_cast<double>(e.t - t0) * 1e-9;
      pairs.emplace_back(e.q, q);
      in_window.push_back(since >= from && since <= to);
      n_window += in_window.back();
    }
    if (n_window < 2)
      throw std::runtime_error(csv.string() + ": fewer than two epochs in the alignment window " +
                               std::to_string(from) + ".." + std::to_string(to) +
                               " s (see --align)");
    fit = fitRotations(pairs, in_window, ts.body_align);
    const nav::EulerZYX w = nav::eulerFromQuaternion(fit.R_nw);
    char buf[512];
    std::snprintf(buf, sizeof buf,
                  "world frame -> NED for %s: roll %.3f pitch %.3f yaw %.3f deg, from %d epochs "
                  "in %.1f..%.1f s\n",
                  s.name.c_str(), w.roll * nav::kRadToDeg, w.pitch * nav::kRadToDeg,
                  w.yaw * nav::kRadToDeg, n_window, from, to);
    *report += buf;
    *report += describeFit(s.name, fit, ts.body_align);
  }
  double first_t = NAN;
  for (const Est& e : est) {
    Quat q;
    if (!refAt(e.t, &q)) continue;
    const double t_s = static_cast<double>(e.t) * 1e-9;
    if (std::isnan(first_t)) first_t = t_s;
    if (t_s - first_t < skip_s) continue;
    if (local) q = fit.R_nw * q * fit.R_rb;
    const nav::EulerZYX te = nav::eulerFromQuaternion(q), ee = nav::eulerFromQuaternion(e.q);
    const double dr = nav::wrapAngle(te.roll - ee.roll), dp = te.pitch - ee.pitch,
                 dh = nav::wrapAngle(te.yaw - ee.yaw);
    ++s.epochs;
    s.se_roll += dr * dr;
    s.se_pitch += dp * dp;
    s.se_heading += dh * dh;
    s.se_angle += std::pow(Eigen::AngleAxisd(q * e.q.conjugate()).angle(), 2);
    s.within5 += std::abs(dh) <= 5 * nav::kDegToRad;
    if (e.std_h > 0 && e.std_t > 0) {
      ++s.nees_n;
      s.nees_heading += dh * dh / (e.std_h * e.std_h);
      s.nees_tilt += (dr * dr + dp * dp) / (e.std_t * e.std_t);
    }
  }
  return s;
}

}  // namespace fusion::app::evaluate_detail
