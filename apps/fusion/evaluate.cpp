// `fusion evaluate`: every estimator of a recorded run against its truth (a simulated run's, or
// --truth), with NEES, aiding counts and CPU; the attitude estimators beside them.
#include "evaluate_detail.hpp"

namespace fusion::app {
namespace {

using namespace evaluate_detail;  // NOLINT: the evaluation's shared helpers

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

}  // namespace fusion::app
