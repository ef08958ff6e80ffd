#pragma once
// `fusion smooth RUN_DIR`: RTS smoothing (core/nav/ins_smoother.hpp) of every estimator of a run
// whose ins_filter recorded its forward pass (`smoother_file: RUN_DIR/smoother_<name>.bin`),
// written as RUN_DIR/nav_<name>_smoothed.csv in the sensor-log nav format at the filter's output
// times, so `fusion evaluate` and `fusion report` show it beside the real-time estimate.
#include <string>

namespace fusion::app {
/// Returns a summary; throws std::runtime_error naming what is missing or corrupt.
std::string smoothRun(const std::string& run_dir);
}  // namespace fusion::app
