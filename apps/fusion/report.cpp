#include "report.hpp"

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <set>
#include <sstream>
#include <stdexcept>

#include "evaluate.hpp"
#include "fusion/estimation/consistency.hpp"
#include "fusion/runlog/health.hpp"
#include "fusion/runlog/nav.hpp"
#include "fusion/runlog/truth.hpp"
#include "gnuplot.hpp"

namespace fusion::app {

namespace fs = std::filesystem;
using sensorlog::CsvReader;
using sensorlog::Row;
using Truth = runlog::TruthRecord;
using runlog::readTruth;
using runlog::truthAt;

namespace {

constexpr double kRadToDeg = 180.0 / M_PI;

std::vector<std::string> estimators(const fs::path& dir) {
  std::vector<std::string> out;
  for (const auto& e : fs::directory_iterator(dir)) {
    const std::string n = e.path().filename().string();
    if (n.rfind("nav_", 0) == 0 && e.path().extension() == ".csv")
      out.push_back(n.substr(4, n.size() - 8));
  }
  std::sort(out.begin(), out.end());
  return out;
}

std::string q(const fs::path& p) {  // a path inside a gnuplot string
  return "'" + p.string() + "'";
}

// One data file per estimator: t_s, north, east (m from the truth's start, or the first fix),
// the errors N E D (m) and their 3 sigma, the heading error and its 3 sigma (deg).
struct Series {
  bool has_errors = false;
};

Series writeEstimator(const fs::path& nav, const std::vector<Truth>* truth,
                      const nav::wgs84::Geodetic& origin, const fs::path& out) {
  runlog::NavReader r(nav.string());
  std::ofstream f(out);
  f << "# t_s north_m east_m err_n err_e err_d 3sd_n 3sd_e 3sd_d err_yaw_deg 3sd_yaw_deg\n";
  f.precision(9);
  Series s;
  runlog::NavRecord row;
  while (r.next(row)) {
    const auto est = nav::wgs84::fromDegrees(row.lat_deg, row.lon_deg, row.alt_m);
    const nav::Vec3 ne = nav::wgs84::geodeticToNed(est, origin);
    f << static_cast<double>(row.t_ns) * 1e-9 << ' ' << ne.x() << ' ' << ne.y();
    Truth t;
    if (truth && truthAt(*truth, row.t_ns, &t)) {
      const nav::Vec3 e = nav::wgs84::geodeticToNed(t.pos, est);
      const nav::Quat qe = row.attitude();
      const double yaw =
          nav::wrapAngle(nav::eulerFromQuaternion(t.q_nb).yaw - nav::eulerFromQuaternion(qe).yaw);
      f << ' ' << e.x() << ' ' << e.y() << ' ' << e.z() << ' ' << 3 * row.std(0) << ' '
        << 3 * row.std(1) << ' ' << 3 * row.std(2) << ' ' << yaw * kRadToDeg << ' '
        << 3 * row.std(8) * kRadToDeg;
      s.has_errors = true;
    }
    f << '\n';
  }
  return s;
}

}  // namespace

Report report(const std::string& run_dir, const std::string& out_dir_in) {
  const fs::path dir(run_dir);
  if (!fs::is_directory(dir)) throw std::runtime_error(run_dir + ": not a run folder");
  const auto names = estimators(dir);
  if (names.empty()) throw std::runtime_error(run_dir + ": no nav_<estimator>.csv to report on");
  if (!haveGnuplot())
    throw std::runtime_error(
        "fusion report draws with gnuplot, which is not installed (Debian: apt install "
        "gnuplot-nox; scripts/dev installs it)");
  const fs::path out = out_dir_in.empty() ? dir / "report" : fs::path(out_dir_in);
  fs::create_directories(out / "data");
  const bool has_truth = fs::exists(dir / "truth.csv");
  std::vector<Truth> truth;
  nav::wgs84::Geodetic origin;
  if (has_truth) {
    truth = readTruth(dir / "truth.csv");
    origin = truth.front().pos;
  } else {
    CsvReader r((dir / ("nav_" + names[0] + ".csv")).string(), {"lat_deg", "lon_deg", "alt_m"});
    Row row;
    if (!r.next(row)) throw std::runtime_error(run_dir + ": empty nav_" + names[0] + ".csv");
    origin = nav::wgs84::fromDegrees(row.values[0], row.values[1], row.values[2]);
  }
  std::map<std::string, Series> series;
  for (const auto& n : names)
    series[n] = writeEstimator(dir / ("nav_" + n + ".csv"), has_truth ? &truth : nullptr, origin,
                               out / "data" / (n + ".dat"));
  if (has_truth) {
    std::ofstream f(out / "data" / "truth.dat");
    f.precision(9);
    for (const auto& t : truth) {
      const nav::Vec3 ne = nav::wgs84::geodeticToNed(t.pos, origin);
      f << static_cast<double>(t.t_ns) * 1e-9 << ' ' << ne.x() << ' ' << ne.y() << '\n';
    }
  }
  // The GNSS fixes the filters were given (gnss.csv), as points: outages show as gaps.
  const bool has_fixes = fs::exists(dir / "gnss.csv");
  if (has_fixes) {
    CsvReader r((dir / "gnss.csv").string(), {"lat_deg", "lon_deg", "alt_m"});
    std::ofstream f(out / "data" / "gnss.dat");
    f.precision(9);
    Row row;
    while (r.next(row)) {
      const nav::Vec3 ne = nav::wgs84::geodeticToNed(
          nav::wgs84::fromDegrees(row.values[0], row.values[1], row.values[2]), origin);
      f << static_cast<double>(row.t_ns) * 1e-9 << ' ' << ne.x() << ' ' << ne.y() << '\n';
    }
  }
  Report rep;
  rep.estimators = names;
  rep.has_truth = has_truth;
  rep.has_fixes = has_fixes;
  rep.out_dir = out.string();
  std::vector<ReportPlot>& plots = rep.plots;
  std::ostringstream gp;
  gp << gnuplotTerminal() << "set grid\n"
     << "set key outside right\nset format y '%g'\n";
  // 1. Trajectories.
  gp << "set output " << q(out / "trajectory.png") << "\nset size ratio -1\n"
     << "set title 'Horizontal trajectory'\nset xlabel 'east (m)'\nset ylabel 'north (m)'\nplot ";
  bool first = true;
  if (has_truth) {
    gp << q(out / "data" / "truth.dat") << " using 3:2 with lines lw 3 lc 'black' title 'truth'";
    first = false;
  }
  if (has_fixes) {
    gp << (first ? "" : ", ") << q(out / "data" / "gnss.dat")
       << " using 3:2 with points pt 7 ps 0.25 lc rgb '#999999' title 'GNSS fixes (gnss.csv)'";
    first = false;
  }
  for (const auto& n : names) {
    gp << (first ? "" : ", ") << q(out / "data" / (n + ".dat")) << " using 3:2 with lines title '"
       << n << "'";
    first = false;
  }
  gp << "\nset size noratio\nunset title\n";
  plots.push_back({"trajectory.png", "Trajectories",
                   std::string(has_truth ? "Every estimator's horizontal track against the truth"
                                         : "Every estimator's horizontal track (no truth in this "
                                           "run)") +
                       (has_fixes ? "; grey points: the GNSS fixes, gaps are outages." : ".")});
  // 2. Errors with 3 sigma bands, one figure per estimator.
  for (const auto& n : names) {
    if (!series[n].has_errors) continue;
    const std::string file = "errors_" + n + ".png";
    const std::string d = q(out / "data" / (n + ".dat"));
    gp << "set output " << q(out / file) << "\nset multiplot layout 4,1 title '" << n
       << ": error (truth - estimate) and its 3-sigma band'\nset xlabel ''\n";
    const char* axis[3] = {"north (m)", "east (m)", "down (m)"};
    for (int i = 0; i < 3; ++i)
      gp << "set ylabel '" << axis[i] << "'\nplot " << d << " using 1:(-$" << 7 + i << "):" << 7 + i
         << " with filledcurves lc rgb '#cfe3ff' title '+-3 sigma', " << d << " using 1:" << 4 + i
         << " with lines lc rgb '#c00000' title 'error'\n";
    gp << "set xlabel 'time (s)'\nset ylabel 'heading (deg)'\nplot " << d
       << " using 1:(-$11):11 with filledcurves lc rgb '#cfe3ff' title '+-3 sigma', " << d
       << " using 1:10 with lines lc rgb '#c00000' title 'error'\nunset multiplot\n";
    plots.push_back({file, n + ": errors",
                     "Position (N, E, D) and heading error of " + n +
                         " against the truth, inside its own 3-sigma band when the covariance "
                         "tells the truth."});
  }
  // 3. NIS of every update against the chi-square 95 % bounds of its degrees of freedom.
  for (const auto& n : names) {
    const fs::path h = dir / ("health_" + n + ".csv");
    if (!fs::exists(h)) continue;
    runlog::HealthReader r(h.string());
    std::map<int, std::ofstream> by_dof;
    runlog::HealthRecord row;
    while (r.next(row)) {
      const int dof = row.nis_dof;
      if (dof < 1 || dof > 9 || !std::isfinite(row.nis)) continue;
      if (!by_dof.count(dof))
        by_dof[dof].open(out / "data" / ("nis_" + n + "_" + std::to_string(dof) + ".dat"));
      by_dof[dof] << static_cast<double>(row.t_ns) * 1e-9 << ' ' << row.nis << '\n';
    }
    if (by_dof.empty()) continue;
    for (auto& [dof, f] : by_dof)
      f.close();
    const std::string file = "nis_" + n + ".png";
    gp << "set output " << q(out / file) << "\nset multiplot layout " << by_dof.size()
       << ",1 title '" << n
       << ": NIS of each update against chi-square 95 % bounds'\nset logscale y\n";
    for (const auto& [dof, f] : by_dof) {
      const auto b = estimation::averageChiSquareBounds(dof, 1, 0.95);
      gp << "set ylabel 'NIS, " << dof << " dof'\nset xlabel 'time (s)'\nplot "
         << q(out / "data" / ("nis_" + n + "_" + std::to_string(dof) + ".dat"))
         << " using 1:2 with points pt 7 ps 0.3 lc rgb '#3060c0' title 'NIS', " << b.lower
         << " with lines dt 2 lc 'black' title sprintf('%.3g', " << b.lower << "), " << b.upper
         << " with lines dt 2 lc 'black' title sprintf('%.3g', " << b.upper << ")\n";
    }
    gp << "unset multiplot\nunset logscale y\n";
    plots.push_back({file, n + ": NIS",
                     "Normalized innovation squared of every update of " + n +
                         ", by degrees of freedom, with the two-sided chi-square 95 % bounds "
                         "(about 5 % of the points belong outside)."});
  }
  // 4. Health status of every component that reports it (0 ok, 1 degraded, 2 failed).
  {
    std::vector<std::string> comps;
    for (const auto& e : fs::directory_iterator(dir)) {
      const std::string fn = e.path().filename().string();
      if (fn.rfind("health_", 0) == 0 && e.path().extension() == ".csv")
        comps.push_back(fn.substr(7, fn.size() - 11));
    }
    std::sort(comps.begin(), comps.end());
    rep.components = comps;
    if (!comps.empty()) {
      gp << "set output " << q(out / "health.png") << "\nset title 'Health status (offset per "
         << "component): 0 ok, 1 degraded, 2 failed'\nset xlabel 'time (s)'\nset ylabel ''\n"
         << "set ytics (";
      for (std::size_t i = 0; i < comps.size(); ++i)
        gp << (i ? ", " : "") << "'" << comps[i] << "' " << 3 * i;
      gp << ")\nset yrange [-0.5:" << 3 * comps.size() - 0.5 << "]\nplot ";
      for (std::size_t i = 0; i < comps.size(); ++i) {
        const fs::path d = out / "data" / ("health_" + comps[i] + ".dat");
        runlog::HealthReader r((dir / ("health_" + comps[i] + ".csv")).string());
        std::ofstream f(d);
        runlog::HealthRecord row;
        while (r.next(row))
          f << static_cast<double>(row.t_ns) * 1e-9 << ' ' << row.status << '\n';
        gp << (i ? ", " : "") << q(d) << " using 1:($2+" << 3 * i << ") with steps title '"
           << comps[i] << "'";
      }
      gp << "\nset ytics auto\nset yrange [*:*]\nunset title\n";
      plots.push_back({"health.png", "Health",
                       "FilterHealth status of every estimator over time (a fault, a silent "
                       "sensor, an isolated local)."});
    }
  }
  {
    std::ofstream f(out / "report.gp");
    f << gp.str();
  }
  if (!runGnuplot(out / "report.gp", out / "gnuplot.log"))
    throw std::runtime_error("gnuplot failed on " + (out / "report.gp").string() + ": see " +
                             (out / "gnuplot.log").string());
  // The page.
  std::string& table = rep.accuracy_table;
  if (has_truth) {
    try {
      table = evaluateRun(run_dir, 10);
    } catch (const std::exception& e) {
      table = std::string("(no evaluation: ") + e.what() + ")";
    }
  }
  std::ofstream html(out / "report.html");
  html << "<!doctype html>\n<html><head><meta charset='utf-8'><title>fusion report: " << run_dir
       << "</title>\n<style>body{font-family:sans-serif;max-width:1040px;margin:auto}"
          "img{max-width:100%}pre{font-size:11px;overflow-x:auto}</style></head><body>\n"
       << "<h1>fusion report</h1>\n<p>Run folder: <code>" << run_dir << "</code>; " << names.size()
       << " estimator(s).</p>\n";
  if (!table.empty()) html << "<h2>Accuracy and consistency</h2>\n<pre>" << table << "</pre>\n";
  for (const auto& p : plots)
    html << "<h2>" << p.title << "</h2>\n<p>" << p.caption << "</p>\n<img src='" << p.file
         << "' alt='" << p.title << "'>\n";
  html << "</body></html>\n";
  return rep;
}

std::string formatReport(const Report& r) {
  std::ostringstream s;
  s << r.plots.size() << " plots and report.html in " << r.out_dir << '\n';
  for (const auto& p : r.plots)
    s << "  " << p.file << '\n';
  return s.str();
}

}  // namespace fusion::app
