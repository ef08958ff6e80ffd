#pragma once
// `fusion evaluate RUN_DIR`: every estimator of a recorded run (nav_<estimator>.csv) against the
// run's truth.csv: position, velocity and attitude RMSE, NEES (9 dof: position, velocity,
// attitude) with its 95 % chi-square interval, samples rejected and CPU per second of data (from
// health_<estimator>.csv). Prints a table and writes it to RUN_DIR/evaluation.txt.
#include <string>

namespace fusion::app {
/// Returns the table; throws std::runtime_error naming a missing or malformed file.
std::string evaluateRun(const std::string& run_dir, double skip_s);

/// A replayed run without truth: every estimator's horizontal position against reference fixes
/// (a recorded GNSS stream, e.g. RTK), overall while the filter had GNSS, and the drift at the
/// end of every gap longer than 5 s in the fixes the filter was given (`gnss.csv` of the run).
/// Writes RUN_DIR/evaluation.txt too.
std::string evaluateAgainstFixes(const std::string& run_dir, const std::string& reference_csv,
                                 const std::string& used_csv);
}  // namespace fusion::app
