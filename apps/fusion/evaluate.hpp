#pragma once
// `fusion evaluate RUN_DIR`: every estimator of a recorded run (nav_<estimator>.csv) against the
// run's truth.csv: position, velocity and attitude RMSE, NEES (9 dof: position, velocity,
// attitude) with its 95 % chi-square interval, samples rejected and CPU per second of data (from
// health_<estimator>.csv). Prints a table and writes it to RUN_DIR/evaluation.txt.
#include <string>

namespace fusion::app {
/// Returns the table; throws std::runtime_error naming a missing or malformed file.
std::string evaluateRun(const std::string& run_dir, double skip_s);
}  // namespace fusion::app
