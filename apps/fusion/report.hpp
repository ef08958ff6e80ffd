#pragma once
// `fusion report RUN_DIR [--out DIR]`: pictures of a recorded run, drawn with gnuplot (Debian's
// gnuplot-nox: a command-line plotting program packaged for decades, no GUI stack, PNG through
// cairo) from data files this command writes: the trajectory of every estimator against the truth,
// each estimator's N/E/D position and heading errors inside its own 3-sigma band, the NIS of every
// update against the chi-square 95 % bounds of its degrees of freedom, and the health status of
// every component over time; plus report.html showing them with the accuracy table. Default
// DIR: RUN_DIR/report. Throws std::runtime_error naming what is missing (gnuplot, nav files).
#include <string>
#include <vector>

namespace fusion::app {

/// One picture of the report.
struct ReportPlot {
  std::string file;     // PNG file name inside Report::out_dir
  std::string title;    // its heading on the page
  std::string caption;  // what it shows
};

/// What `fusion report` made: the CLI prints formatReport() of it, tests assert on it.
struct Report {
  std::string out_dir;                  // where the pictures, report.html and data/ are
  std::vector<std::string> estimators;  // from the run's nav_<estimator>.csv, sorted
  std::vector<std::string> components;  // with a health_<component>.csv, sorted (health.png)
  bool has_truth = false;               // truth.csv: error plots and the accuracy table
  bool has_fixes = false;               // gnss.csv: the fixes on the trajectory plot
  std::vector<ReportPlot> plots;        // in page order
  std::string accuracy_table;           // fusion evaluate's table on the page (empty: no truth)
};

/// Writes the report of a run folder into out_dir (empty: RUN_DIR/report).
Report report(const std::string& run_dir, const std::string& out_dir);
/// The summary the CLI prints: how many plots, where, and each file.
std::string formatReport(const Report& r);

}  // namespace fusion::app
