#include "evaluate.hpp"

#include <Eigen/Cholesky>
#include <Eigen/SVD>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <limits>
#include <map>
#include <set>
#include <sstream>
#include <stdexcept>
#include <vector>

#include "fusion/estimation/consistency.hpp"
#include "fusion/nav/ins_ekf.hpp"
#include "fusion/nav/rotation.hpp"
#include "fusion/nav/wgs84.hpp"
#include "fusion/runlog/faults.hpp"
#include "fusion/runlog/health.hpp"
#include "fusion/runlog/nav.hpp"
#include "fusion/runlog/truth.hpp"
#include "fusion/runtime/launch.hpp"
#include "fusion/sensorlog/csv.hpp"

namespace fusion::app {
namespace {

namespace fs = std::filesystem;
using nav::Quat;
using nav::Vec3;
using sensorlog::CsvReader;
using sensorlog::Row;
using Truth = runlog::TruthRecord;
using runlog::readTruth;
using runlog::truthAt;

struct Stats {
  std::string name;
  long epochs = 0;
  double se_h = 0, se_v = 0, se_vel = 0, se_att = 0, se_yaw = 0, nees = 0;
  double nees_block[3] = {0, 0, 0};  // position, velocity, attitude (3 dof each)
  long nees_n = 0, nees_inside = 0;
  double rejected = NAN, accepted = NAN, cpu_s = NAN;
  double first_t = 0, last_t = 0;
  std::vector<std::pair<int64_t, double>> hor2;  // (t, squared horizontal error) of each epoch
};

// A reference trajectory in a world frame of its own (motion capture): body position and attitude.
struct LocalRef {
  int64_t t;
  Vec3 p;
  Quat q;
};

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

// The world rotation R_nw (over the window's pairs) and, with body, the body rotation R_rb (from
// the relative motions of every pair) of C_nb(est) = R_nw C_wb(ref) R_rb.
struct RotationFit {
  Quat R_nw = Quat::Identity(), R_rb = Quat::Identity();
  double residual_deg = 0;  // RMS of the rotation left over every pair
  double ref_span_deg = 0;  // the largest angle between the reference's attitudes
};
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

// One attitude estimator (heading_<name>.csv: heading, roll, pitch and their sigmas) against
// the truth's attitude: geodetic truth as it is, a local reference through its world (and, with
// body_align, body) rotation fitted to this estimator.
struct AttitudeStats {
  std::string name;
  long epochs = 0, within5 = 0, nees_n = 0;
  double se_roll = 0, se_pitch = 0, se_heading = 0, se_angle = 0, nees_heading = 0, nees_tilt = 0;
};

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

}  // namespace

Evaluation evaluate(const std::string& run_dir, double skip_s, const TruthSource& source) {
  const TruthSource& ts = source;
  const fs::path dir(run_dir);
  if (!fs::is_directory(dir)) throw std::runtime_error(run_dir + ": not a run folder");
  const fs::path truth_file = ts.file.empty() ? dir / "truth.csv" : fs::path(ts.file);
  if (!fs::exists(truth_file))
    throw std::runtime_error(ts.file.empty()
                                 ? run_dir +
                                       ": no truth.csv (only simulated runs have a truth; give "
                                       "--truth FILE for a reference trajectory, --reference for "
                                       "GNSS fixes)"
                                 : ts.file + ": cannot open");
  // A geodetic truth (truth.csv's columns), or a local reference aligned per estimator.
  bool local = false;
  {
    CsvReader probe(truth_file.string(), {}, {"lat_deg", "x_m"});
    local = !probe.has("lat_deg");
    if (local && !probe.has("x_m"))
      throw std::runtime_error(truth_file.string() +
                               ": neither a geodetic truth (lat_deg, lon_deg, alt_m, vel_*_mps, "
                               "qw..qz) nor a local reference (x_m, y_m, z_m, qw..qz)");
  }
  std::vector<Truth> truth;
  std::vector<LocalRef> local_ref;
  if (local)
    local_ref = readLocalReference(truth_file.string());
  else
    truth = readTruth(truth_file);
  std::string align_report;
  const auto bounds = estimation::averageChiSquareBounds(9, 1, 0.95);
  std::vector<fs::path> navs, headings;
  for (const auto& e : fs::directory_iterator(dir)) {
    const std::string n = e.path().filename().string();
    if (e.path().extension() != ".csv") continue;
    if (n.rfind("nav_", 0) == 0) navs.push_back(e.path());
    if (n.rfind("heading_", 0) == 0) headings.push_back(e.path());
  }
  std::sort(navs.begin(), navs.end());
  std::sort(headings.begin(), headings.end());
  if (navs.empty() && headings.empty())
    throw std::runtime_error(run_dir + ": no nav_<estimator>.csv and no heading_<estimator>.csv");
  std::vector<AttitudeStats> attitude;
  for (const auto& p : headings)
    attitude.push_back(scoreAttitude(p, local ? nullptr : &truth, local ? &local_ref : nullptr, ts,
                                     skip_s, &align_report));
  std::vector<Stats> all;
  for (const auto& p : navs) {
    Stats s;
    s.name = p.stem().string().substr(4);
    if (local) truth = alignReference(local_ref, p, ts, &align_report);
    runlog::NavReader r(p.string(), runlog::NavNeeds::kScoring);
    runlog::NavRecord row;
    bool first = true;
    while (r.next(row)) {
      Truth t;
      if (!truthAt(truth, row.t_ns, &t)) continue;
      const double t_s = static_cast<double>(row.t_ns) * 1e-9;
      if (first) {
        s.first_t = t_s;
        first = false;
      }
      s.last_t = t_s;
      if (t_s - s.first_t < skip_s) continue;
      const nav::wgs84::Geodetic est = nav::wgs84::fromDegrees(row.lat_deg, row.lon_deg, row.alt_m);
      const Quat q = row.attitude();
      namespace es = nav::error_state;
      Eigen::Matrix<double, es::kNavStates, 1> e;
      e.segment<3>(es::kPosition) = nav::wgs84::geodeticToNed(t.pos, est);
      e.segment<3>(es::kVelocity) = t.vel_ned_mps - row.vel_ned_mps;
      e.segment<3>(es::kAttitude) = nav::rotationVectorFromQuaternion(t.q_nb * q.conjugate());
      const Eigen::Matrix<double, 9, 9> P = row.cov;
      ++s.epochs;
      s.se_h += e.segment<2>(0).squaredNorm();
      s.hor2.emplace_back(row.t_ns, e.segment<2>(0).squaredNorm());
      s.se_v += e(2) * e(2);
      s.se_vel += e.segment<3>(es::kVelocity).squaredNorm();
      s.se_att += e.segment<3>(es::kAttitude).squaredNorm();
      const double yaw_err =
          nav::wrapAngle(nav::eulerFromQuaternion(t.q_nb).yaw - nav::eulerFromQuaternion(q).yaw);
      s.se_yaw += yaw_err * yaw_err;
      Eigen::LDLT<Eigen::Matrix<double, 9, 9>> ldlt(P);
      if (P.allFinite() && ldlt.info() == Eigen::Success && ldlt.isPositive()) {
        const double n = e.dot(ldlt.solve(e));
        s.nees += n;
        ++s.nees_n;
        s.nees_inside += n >= bounds.lower && n <= bounds.upper;
        for (int b = 0; b < 3; ++b) {
          const Vec3 eb = e.segment<3>(3 * b);
          s.nees_block[b] += eb.dot(P.block<3, 3>(3 * b, 3 * b).ldlt().solve(eb));
        }
      }
    }
    const fs::path h = dir / ("health_" + s.name + ".csv");
    if (fs::exists(h)) {
      if (const auto last = runlog::lastHealth(h.string())) {
        s.accepted = static_cast<double>(last->accepted);
        s.rejected = static_cast<double>(last->rejected);
        s.cpu_s = last->cpu_s;
      }
    }
    all.push_back(s);
  }
  Evaluation ev;
  for (const auto& s : all) {
    EstimatorScore e;
    e.name = s.name;
    e.epochs = s.epochs;
    const double n = static_cast<double>(std::max<long>(1, s.epochs));
    const double span = s.last_t - s.first_t;
    const double nn = s.nees_n ? static_cast<double>(s.nees_n) : NAN;
    e.hor_m = std::sqrt(s.se_h / n);
    e.vert_m = std::sqrt(s.se_v / n);
    e.vel_mps = std::sqrt(s.se_vel / n);
    e.att_deg = std::sqrt(s.se_att / n) * nav::kRadToDeg;
    e.yaw_deg = std::sqrt(s.se_yaw / n) * nav::kRadToDeg;
    e.nees = s.nees_n ? s.nees / static_cast<double>(s.nees_n) : NAN;
    e.in95_percent =
        s.nees_n ? 100.0 * static_cast<double>(s.nees_inside) / static_cast<double>(s.nees_n) : NAN;
    e.accepted = s.accepted;
    e.rejected = s.rejected;
    e.cpu_ms_per_s = span > 0 ? s.cpu_s / span * 1e3 : NAN;
    e.nees_pos = s.nees_block[0] / nn;
    e.nees_vel = s.nees_block[1] / nn;
    e.nees_att = s.nees_block[2] / nn;
    ev.estimators.push_back(e);
  }
  for (const auto& a : attitude) {
    AttitudeScore e;
    e.name = a.name;
    e.epochs = a.epochs;
    const double n = static_cast<double>(std::max<long>(1, a.epochs));
    const double nn = a.nees_n ? static_cast<double>(a.nees_n) : NAN;
    e.roll_deg = std::sqrt(a.se_roll / n) * nav::kRadToDeg;
    e.pitch_deg = std::sqrt(a.se_pitch / n) * nav::kRadToDeg;
    e.heading_deg = std::sqrt(a.se_heading / n) * nav::kRadToDeg;
    e.angle_deg = std::sqrt(a.se_angle / n) * nav::kRadToDeg;
    e.heading_within_5deg_percent = 100.0 * static_cast<double>(a.within5) / n;
    e.nees_heading = a.nees_heading / nn;
    e.nees_tilt = a.nees_tilt / nn / 2;
    ev.attitude.push_back(e);
  }
  // Horizontal RMSE of every estimator inside each GNSS outage of the scenario (faults.csv).
  if (fs::exists(dir / "faults.csv")) {
    for (const auto& f : runlog::readFaults((dir / "faults.csv").string())) {
      if (f.sensor != "gnss" || f.kind != "outage") continue;
      OutageScore o;
      o.from_ns = f.t_ns;
      o.to_ns = f.end_ns;
      for (const auto& st : all) {
        double se = 0;
        long n = 0;
        for (const auto& [t, e2] : st.hor2)
          if (t >= o.from_ns && t < o.to_ns) {
            se += e2;
            ++n;
          }
        if (n > 0) o.hor_m.emplace_back(st.name, std::sqrt(se / static_cast<double>(n)));
      }
      ev.gnss_outages.push_back(o);
    }
  }

  // The text: printed from the scores above, so what the CLI says is what a caller gets.
  std::ostringstream os;
  char buf[1024];
  // Every estimator scored: navigation and attitude (ahrs, compass) alike.
  std::snprintf(buf, sizeof buf, "%s: %zu estimator(s) against %s (first %.0f s of each skipped)\n",
                run_dir.c_str(), all.size() + attitude.size(),
                ts.file.empty() ? "truth.csv" : truth_file.string().c_str(), skip_s);
  os << buf << align_report;
  if (!ev.estimators.empty()) {
    std::snprintf(buf, sizeof buf,
                  "%-20s %7s %9s %9s %9s %9s %9s %8s %10s %9s %9s %10s %6s %6s %6s\n", "estimator",
                  "epochs", "hor_m", "vert_m", "vel_mps", "att_deg", "yaw_deg", "NEES", "in95%",
                  "accepted", "rejected", "cpu_ms/s", "N_pos", "N_vel", "N_att");
    os << buf;
    for (const auto& e : ev.estimators) {
      std::snprintf(
          buf, sizeof buf,
          "%-20s %7ld %9.3f %9.3f %9.3f %9.3f %9.3f %8.2f %9.1f%% %9.0f %9.0f %10.3f %6.2f %6.2f "
          "%6.2f\n",
          e.name.c_str(), e.epochs, e.hor_m, e.vert_m, e.vel_mps, e.att_deg, e.yaw_deg, e.nees,
          e.in95_percent, e.accepted, e.rejected, e.cpu_ms_per_s, e.nees_pos, e.nees_vel,
          e.nees_att);
      os << buf;
    }
    std::snprintf(
        buf, sizeof buf,
        "RMSE: hor_m horizontal position, vert_m height, vel_mps 3-D velocity, att_deg 3-D "
        "attitude, yaw_deg heading. NEES: mean over the epochs of the 9-dof position/"
        "velocity/attitude NEES (a consistent filter: 9); in95%%: share of epochs inside "
        "the chi-square(9) 95 %% interval [%.2f, %.2f]. accepted/rejected: aiding updates. "
        "cpu_ms/s: CPU of the estimator's callbacks per second of data. N_pos, N_vel, N_att: "
        "mean NEES of the position, velocity and attitude blocks alone (3 dof each: a "
        "consistent filter gives 3), which says where an overconfident filter is wrong.\n",
        bounds.lower, bounds.upper);
    os << buf;
  }
  if (!ev.attitude.empty()) {
    std::snprintf(buf, sizeof buf, "%-20s %7s %9s %9s %11s %9s %9s %9s %9s\n", "attitude", "epochs",
                  "roll_deg", "pitch_deg", "heading_deg", "angle_deg", "head<=5", "NEES_h",
                  "NEES_t");
    os << buf;
    for (const auto& a : ev.attitude) {
      std::snprintf(buf, sizeof buf, "%-20s %7ld %9.3f %9.3f %11.3f %9.3f %8.1f%% %9.2f %9.2f\n",
                    a.name.c_str(), a.epochs, a.roll_deg, a.pitch_deg, a.heading_deg, a.angle_deg,
                    a.heading_within_5deg_percent, a.nees_heading, a.nees_tilt);
      os << buf;
    }
    os << "attitude: RMSE of roll, pitch, heading and of the whole rotation angle; head<=5: share "
          "of epochs with the heading within 5 deg; NEES_h: mean heading NEES (1 dof: a "
          "consistent estimator gives 1), NEES_t: mean tilt NEES per axis (roll and pitch against "
          "the one published tilt sigma: 1).\n";
  }
  for (const auto& o : ev.gnss_outages) {
    std::snprintf(buf, sizeof buf, "GNSS outage %.1f-%.1f s, horizontal RMSE (m):",
                  static_cast<double>(o.from_ns) * 1e-9, static_cast<double>(o.to_ns) * 1e-9);
    os << buf;
    for (const auto& [name, rmse] : o.hor_m) {
      std::snprintf(buf, sizeof buf, " %s %.3f", name.c_str(), rmse);
      os << buf;
    }
    os << '\n';
  }
  ev.text = os.str();
  return ev;
}

const EstimatorScore* Evaluation::estimator(const std::string& name) const {
  for (const auto& e : estimators)
    if (e.name == name) return &e;
  return nullptr;
}

const AttitudeScore* Evaluation::attitudeOf(const std::string& name) const {
  for (const auto& a : attitude)
    if (a.name == name) return &a;
  return nullptr;
}

std::string evaluateRun(const std::string& run_dir, double skip_s,
                        std::vector<std::string>* no_epochs, const TruthSource& source) {
  const Evaluation ev = evaluate(run_dir, skip_s, source);
  if (no_epochs) {
    for (const auto& e : ev.estimators)
      if (e.epochs == 0) no_epochs->push_back(e.name);
    for (const auto& a : ev.attitude)
      if (a.epochs == 0) no_epochs->push_back(a.name);
  }
  std::ofstream(fs::path(run_dir) / "evaluation.txt") << ev.text;
  return ev.text;
}

int fixQualityRank(int fix_type) {
  return fix_type >= 1 && fix_type <= 3 ? fix_type : 0;  // dead reckoning (4) and none: 0
}

const char* fixQualityName(int rank) {
  switch (rank) {
    case 1:
      return "single";
    case 2:
      return "float";
    case 3:
      return "fixed";
    default:
      return "any";
  }
}

std::string evaluateAgainstFixes(const std::string& run_dir, const std::string& reference_csv,
                                 const std::string& used_csv, const std::vector<double>* lever,
                                 int min_reference_quality) {
  const fs::path dir(run_dir);
  // The fixes of a file; with min_quality > 0 only those of that quality rank or better.
  std::size_t ref_rows = 0;
  auto readFixes = [](const fs::path& p, int min_quality, std::size_t* rows) {
    std::vector<std::string> cols{"lat_deg", "lon_deg", "alt_m"};
    if (min_quality > 0) cols.push_back("fix_type");
    CsvReader r(p.string(), cols);
    std::vector<std::pair<int64_t, nav::wgs84::Geodetic>> out;
    Row row;
    while (r.next(row)) {
      if (rows) ++*rows;
      if (min_quality > 0 && fixQualityRank(static_cast<int>(row.values[3])) < min_quality)
        continue;
      out.push_back(
          {row.t_ns, nav::wgs84::fromDegrees(row.values[0], row.values[1], row.values[2])});
    }
    return out;
  };
  const auto ref = readFixes(dir / reference_csv, min_reference_quality, &ref_rows);
  const auto used = readFixes(dir / used_csv, 0, nullptr);
  if (ref.empty())
    throw std::runtime_error(
        run_dir + "/" + reference_csv + ": no reference fix" +
        (min_reference_quality > 0 && ref_rows > 0
             ? " of the asked quality (" + std::to_string(ref_rows) + " fixes, none good enough)"
             : ""));
  if (used.empty()) throw std::runtime_error(run_dir + "/" + used_csv + ": no fixes");
  if (lever && lever->size() != 3)
    throw std::invalid_argument("--lever-arm needs three numbers x,y,z (m, body frame)");
  std::set<int64_t> used_t;  // the stamps of the fixes the estimators had
  for (const auto& u : used)
    used_t.insert(u.first);
  std::vector<std::pair<int64_t, int64_t>> gaps;  // (last fix before, first fix after)
  for (std::size_t i = 1; i < used.size(); ++i)
    if (used[i].first - used[i - 1].first > 5'000'000'000)
      gaps.push_back({used[i - 1].first, used[i].first});

  // The antenna's offset from the IMU, per estimator: --lever-arm, or the estimator's own
  // lever_arm_m in the run's launch.yaml (an integration filter or nav_now: its first local's).
  std::map<std::string, runtime::RecordedComponent> recorded;
  if (!lever && fs::exists(dir / "launch.yaml"))
    recorded = runtime::readRecordedComponents((dir / "launch.yaml").string());
  auto leverOf = [&](const std::string& name) -> std::pair<Vec3, std::string> {
    if (lever) return {Vec3((*lever)[0], (*lever)[1], (*lever)[2]), "--lever-arm"};
    auto own = [&](const std::string& c) -> const std::vector<double>* {
      const auto it = recorded.find(c);
      if (it == recorded.end()) return nullptr;
      const auto l = it->second.number_lists.find("lever_arm_m");
      return l != it->second.number_lists.end() && l->second.size() == 3 ? &l->second : nullptr;
    };
    auto firstLocal = [&](const std::string& master) -> std::string {
      const auto it = recorded.find(master);
      if (it == recorded.end() || !it->second.scalars.count("locals")) return "";
      const std::string& l = it->second.scalars.at("locals");
      std::string first = l.substr(0, l.find(','));
      first.erase(0, first.find_first_not_of(' '));
      first.erase(first.find_last_not_of(' ') + 1);
      return first;
    };
    // A smoothed pass (fusion smooth: nav_<filter>_smoothed.csv) is its filter's.
    std::string from = name;
    const std::string smoothed = "_smoothed";
    if (from.size() > smoothed.size() && !recorded.count(from) &&
        from.compare(from.size() - smoothed.size(), smoothed.size(), smoothed) == 0)
      from.erase(from.size() - smoothed.size());
    const auto it = recorded.find(from);
    if (it != recorded.end() && it->second.type == "nav_now")
      for (const auto& [n, c] : recorded)
        if (c.type == "integration_filter") {
          from = n;
          break;
        }
    if (recorded.count(from) && recorded.at(from).type == "integration_filter")
      from = firstLocal(from);
    if (const auto* l = own(from))
      return {Vec3((*l)[0], (*l)[1], (*l)[2]), "lever_arm_m of " + from};
    return {Vec3::Zero(), recorded.empty() ? "none (no launch.yaml)" : "none (" + name + ")"};
  };

  std::ostringstream os;
  char buf[512];
  std::snprintf(buf, sizeof buf,
                "%s: horizontal position at the antenna against %s, the estimate interpolated at "
                "each of its %zu fixes%s (at a fix the estimators had, the first estimate after "
                "it moved back by its velocity: the update's jump is not interpolated); %zu GNSS "
                "gaps > 5 s in %s (drift: at the last withheld fix of each; RMS: over the gap)\n",
                run_dir.c_str(), reference_csv.c_str(), ref.size(),
                min_reference_quality > 0
                    ? (" of quality " + std::string(fixQualityName(min_reference_quality)) +
                       " or better (of " + std::to_string(ref_rows) + ")")
                          .c_str()
                    : "",
                gaps.size(), used_csv.c_str());
  os << buf;
  {
    // The fixes the estimators were given, scored the same way (each at the reference fix
    // nearest in time, within 50 ms): what an estimator has to beat. Also from the first
    // estimate on (a filter that aligns on the move has none before).
    int64_t first_estimate = std::numeric_limits<int64_t>::max();
    for (const auto& e : fs::directory_iterator(dir)) {
      const std::string n = e.path().filename().string();
      if (n.rfind("nav_", 0) != 0 || e.path().extension() != ".csv") continue;
      runlog::NavReader r(e.path().string(), runlog::NavNeeds::kPose);
      runlog::NavRecord row;
      if (r.next(row)) first_estimate = std::min(first_estimate, row.t_ns);
    }
    double se = 0, se_est = 0;
    long n = 0, n_est = 0;
    std::size_t j = 0;
    for (const auto& [t, g] : ref) {
      while (j + 1 < used.size() &&
             std::llabs(used[j + 1].first - t) <= std::llabs(used[j].first - t))
        ++j;
      if (std::llabs(used[j].first - t) > 50'000'000) continue;
      const double h2 = nav::wgs84::geodeticToNed(used[j].second, g).head<2>().squaredNorm();
      se += h2;
      ++n;
      if (t >= first_estimate) {
        se_est += h2;
        ++n_est;
      }
    }
    std::snprintf(buf, sizeof buf,
                  "%-14s the fixes themselves: RMSE %.3f m over %ld epochs, from the first "
                  "estimate on: %.3f m over %ld\n",
                  used_csv.c_str(), n ? std::sqrt(se / static_cast<double>(n)) : NAN, n,
                  n_est ? std::sqrt(se_est / static_cast<double>(n_est)) : NAN, n_est);
    os << buf;
  }
  for (const auto& e : fs::directory_iterator(dir)) {
    const std::string n = e.path().filename().string();
    if (n.rfind("nav_", 0) != 0 || e.path().extension() != ".csv") continue;
    const std::string name = e.path().stem().string().substr(4);
    struct Est {
      int64_t t;
      nav::wgs84::Geodetic p;
      Quat q;
      Vec3 v;
    };
    std::vector<Est> est;
    {
      runlog::NavReader r(e.path().string(), runlog::NavNeeds::kPose);
      runlog::NavRecord row;
      while (r.next(row))
        est.push_back({row.t_ns, nav::wgs84::fromDegrees(row.lat_deg, row.lon_deg, row.alt_m),
                       row.attitude(), row.vel_ned_mps});
    }
    const auto [l_b, l_from] = leverOf(name);
    double se = 0;
    long cnt = 0, unbracketed = 0;
    std::vector<double> drift(gaps.size(), NAN), gap_se(gaps.size(), 0), growth(gaps.size(), NAN);
    std::vector<long> gap_n(gaps.size(), 0);
    // The error (N, E) at the last reference fix before each gap: the gap's drift is also given
    // as the change from it, free of an error the estimate and its fixes share (a biased sky).
    std::vector<Eigen::Vector2d> before(gaps.size(), Eigen::Vector2d::Constant(NAN));
    double all_se = 0;
    long all_n = 0;
    std::vector<int64_t> drift_t(gaps.size(), 0);
    std::size_t j = 0;
    for (const auto& [t, g] : ref) {
      if (est.empty() || t < est.front().t || t > est.back().t) continue;
      while (j + 1 < est.size() && est[j + 1].t <= t)
        ++j;
      const Est& a = est[j];
      const Est& b = j + 1 < est.size() ? est[j + 1] : est[j];
      // No interpolation across a hole in the estimate (more than 2 s between its epochs).
      if (b.t - a.t > 2'000'000'000) {
        ++unbracketed;
        continue;
      }
      const double f =
          b.t > a.t ? static_cast<double>(t - a.t) / static_cast<double>(b.t - a.t) : 0;
      const Vec3 d = nav::wgs84::geodeticToNed(b.p, a.p);
      nav::wgs84::Geodetic p = nav::wgs84::nedToGeodetic(f * d, a.p);
      Quat q = a.q.slerp(f, b.q);
      // A fix the estimator fused at t makes its estimate jump there: the filtered estimate at t
      // is the one after the jump, so the next epoch moved back by its own velocity.
      if (t > a.t && t < b.t && used_t.count(t) && b.v.allFinite()) {
        p = nav::wgs84::nedToGeodetic(-b.v * (static_cast<double>(b.t - t) * 1e-9), b.p);
        q = b.q;
      }
      const nav::wgs84::Geodetic ant =
          nav::wgs84::nedToGeodetic(nav::dcmFromQuaternion(q) * l_b, p);
      const Eigen::Vector2d e2 = nav::wgs84::geodeticToNed(ant, g).head<2>();
      const double h = e2.norm();
      all_se += h * h;
      ++all_n;
      bool in_gap = false;
      for (std::size_t k = 0; k < gaps.size(); ++k) {
        if (t <= gaps[k].first) before[k] = e2;
        if (t > gaps[k].first && t < gaps[k].second) {
          in_gap = true;
          drift_t[k] = t;  // the reference is in time order: the last one wins
          drift[k] = h;
          growth[k] = (e2 - before[k]).norm();
          gap_se[k] += h * h;
          ++gap_n[k];
        }
      }
      if (!in_gap) {
        se += h * h;
        ++cnt;
      }
    }
    std::snprintf(buf, sizeof buf,
                  "%-14s with GNSS: RMSE %.3f m over %ld epochs, all: %.3f m over %ld (lever arm "
                  "[%.3g, %.3g, %.3g] m, %s%s); drift at the end of each gap:",
                  name.c_str(), cnt ? std::sqrt(se / static_cast<double>(cnt)) : NAN, cnt,
                  all_n ? std::sqrt(all_se / static_cast<double>(all_n)) : NAN, all_n, l_b.x(),
                  l_b.y(), l_b.z(), l_from.c_str(),
                  unbracketed ? (", " + std::to_string(unbracketed) +
                                 " fixes inside a hole of the estimate skipped")
                                    .c_str()
                              : "");
    os << buf;
    double sum = 0, worst = 0;
    long covered = 0;
    for (std::size_t k = 0; k < gaps.size(); ++k) {
      std::snprintf(buf, sizeof buf, " %.1f s gap: %.2f m (RMS %.2f m, %.2f m from its start);",
                    static_cast<double>(gaps[k].second - gaps[k].first) * 1e-9, drift[k],
                    gap_n[k] ? std::sqrt(gap_se[k] / static_cast<double>(gap_n[k])) : NAN,
                    growth[k]);
      os << buf;
      if (std::isfinite(drift[k])) {
        sum += drift[k];
        worst = std::max(worst, drift[k]);
        ++covered;
      }
    }
    if (!gaps.empty()) {
      double gsum = 0;
      long gn = 0;
      for (const double g : growth)
        if (std::isfinite(g)) {
          gsum += g;
          ++gn;
        }
      std::snprintf(buf, sizeof buf,
                    " gaps covered %ld of %zu, drift mean %.2f m, worst %.2f m, from the start "
                    "mean %.2f m",
                    covered, gaps.size(), covered ? sum / static_cast<double>(covered) : NAN, worst,
                    gn ? gsum / static_cast<double>(gn) : NAN);
      os << buf;
    }
    os << "\n";
  }
  std::ofstream(dir / "evaluation.txt") << os.str();
  return os.str();
}

}  // namespace fusion::app
