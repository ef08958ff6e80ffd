#pragma once
// `fusion report RUN_DIR [--out DIR]`: pictures of a recorded run, drawn with gnuplot (Debian's
// gnuplot-nox: a command-line plotting program packaged for decades, no GUI stack, PNG through
// cairo) from data files this command writes: the trajectory of every estimator against the truth,
// each estimator's N/E/D position and heading errors inside its own 3-sigma band, the NIS of every
// update against the chi-square 95 % bounds of its degrees of freedom, and the health status of
// every component over time; plus report.html showing them with the accuracy table. Default
// DIR: RUN_DIR/report. Throws std::runtime_error naming what is missing (gnuplot, nav files).
#include <string>

namespace fusion::app {
/// Returns a summary listing the files written.
std::string report(const std::string& run_dir, const std::string& out_dir);
}  // namespace fusion::app
