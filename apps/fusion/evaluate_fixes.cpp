// `fusion evaluate --reference`: a replay without truth, every estimator against reference
// fixes (an RTK stream) at the GNSS antenna, with the GNSS gaps' drift.
#include "evaluate_detail.hpp"

namespace fusion::app {

using namespace evaluate_detail;  // NOLINT: the evaluation's shared helpers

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

namespace {

using Fixes = std::vector<std::pair<int64_t, nav::wgs84::Geodetic>>;

// The fixes of a file; with min_quality > 0 only those of that quality rank or better (*rows:
// how many the file has).
Fixes readFixes(const fs::path& p, int min_quality, std::size_t* rows) {
  std::vector<std::string> cols{"lat_deg", "lon_deg", "alt_m"};
  if (min_quality > 0) cols.push_back("fix_type");
  CsvReader r(p.string(), cols);
  Fixes out;
  Row row;
  while (r.next(row)) {
    if (rows) ++*rows;
    if (min_quality > 0 && fixQualityRank(static_cast<int>(row.values[3])) < min_quality) continue;
    out.push_back({row.t_ns, nav::wgs84::fromDegrees(row.values[0], row.values[1], row.values[2])});
  }
  return out;
}

// The antenna's offset from the IMU for one estimator: --lever-arm, or the estimator's own
// lever_arm_m in the run's launch.yaml (an integration filter or nav_now: its first local's; a
// smoothed pass: its filter's). With where it came from.
std::pair<Vec3, std::string> leverArmOf(
    const std::string& name, const std::vector<double>* lever,
    const std::map<std::string, runtime::RecordedComponent>& recorded) {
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
  if (const auto* l = own(from)) return {Vec3((*l)[0], (*l)[1], (*l)[2]), "lever_arm_m of " + from};
  return {Vec3::Zero(), recorded.empty() ? "none (no launch.yaml)" : "none (" + name + ")"};
}

// The fixes the estimators were given, scored the same way (each at the reference fix nearest in
// time, within 50 ms): what an estimator has to beat. Also from the first estimate on (a filter
// that aligns on the move has none before). One line.
std::string scoreGivenFixes(const fs::path& dir, const Fixes& ref, const Fixes& used,
                            const std::string& used_csv) {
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
  char buf[512];
  std::snprintf(buf, sizeof buf,
                "%-14s the fixes themselves: RMSE %.3f m over %ld epochs, from the first "
                "estimate on: %.3f m over %ld\n",
                used_csv.c_str(), n ? std::sqrt(se / static_cast<double>(n)) : NAN, n,
                n_est ? std::sqrt(se_est / static_cast<double>(n_est)) : NAN, n_est);
  return buf;
}

// One estimator (nav_<name>.csv) against the reference fixes: with GNSS, over all epochs, and
// each gap's error at its end, RMS and change from the error before it. One line.
std::string scoreEstimator(const fs::path& nav_csv, const std::string& name, const Fixes& ref,
                           const std::set<int64_t>& used_t,
                           const std::vector<std::pair<int64_t, int64_t>>& gaps, const Vec3& l_b,
                           const std::string& l_from) {
  std::ostringstream os;
  char buf[512];
  struct Est {
    int64_t t;
    nav::wgs84::Geodetic p;
    Quat q;
    Vec3 v;
  };
  std::vector<Est> est;
  {
    runlog::NavReader r(nav_csv.string(), runlog::NavNeeds::kPose);
    runlog::NavRecord row;
    while (r.next(row))
      est.push_back({row.t_ns, nav::wgs84::fromDegrees(row.lat_deg, row.lon_deg, row.alt_m),
                     row.attitude(), row.vel_ned_mps});
  }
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
    const double f = b.t > a.t ? static_cast<double>(t - a.t) / static_cast<double>(b.t - a.t) : 0;
    const Vec3 d = nav::wgs84::geodeticToNed(b.p, a.p);
    nav::wgs84::Geodetic p = nav::wgs84::nedToGeodetic(f * d, a.p);
    Quat q = a.q.slerp(f, b.q);
    // A fix the estimator fused at t makes its estimate jump there: the filtered estimate at t
    // is the one after the jump, so the next epoch moved back by its own velocity.
    if (t > a.t && t < b.t && used_t.count(t) && b.v.allFinite()) {
      p = nav::wgs84::nedToGeodetic(-b.v * (static_cast<double>(b.t - t) * 1e-9), b.p);
      q = b.q;
    }
    const nav::wgs84::Geodetic ant = nav::wgs84::nedToGeodetic(nav::dcmFromQuaternion(q) * l_b, p);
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
                  gap_n[k] ? std::sqrt(gap_se[k] / static_cast<double>(gap_n[k])) : NAN, growth[k]);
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
  return os.str();
}

}  // namespace

std::string evaluateAgainstFixes(const std::string& run_dir, const std::string& reference_csv,
                                 const std::string& used_csv, const std::vector<double>* lever,
                                 int min_reference_quality) {
  const fs::path dir(run_dir);
  std::size_t ref_rows = 0;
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

  std::map<std::string, runtime::RecordedComponent> recorded;
  if (!lever && fs::exists(dir / "launch.yaml"))
    recorded = runtime::readRecordedComponents((dir / "launch.yaml").string());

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
  os << scoreGivenFixes(dir, ref, used, used_csv);
  for (const auto& e : fs::directory_iterator(dir)) {
    const std::string n = e.path().filename().string();
    if (n.rfind("nav_", 0) != 0 || e.path().extension() != ".csv") continue;
    const std::string name = e.path().stem().string().substr(4);
    const auto [l_b, l_from] = leverArmOf(name, lever, recorded);
    os << scoreEstimator(e.path(), name, ref, used_t, gaps, l_b, l_from);
  }
  std::ofstream(dir / "evaluation.txt") << os.str();
  return os.str();
}

}  // namespace fusion::app
