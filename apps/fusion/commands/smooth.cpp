// `fusion smooth RUN_DIR`: RTS smoothing of the recorded forward passes.
#include <fmt/core.h>

#include <memory>

#include "command.hpp"
#include "smooth.hpp"

namespace fusion::cli {

Command addSmooth(CLI::App& parent) {
  auto run_dir = std::make_shared<std::string>();
  CLI::App* app = parent.add_subcommand(
      "smooth", "RTS smoothing of the recorded forward passes (nav_*_smoothed.csv)");
  app->add_option("RUN_DIR", *run_dir, "a recorded run folder")
      ->required()
      ->check(existingDirectory());
  app->footer(
      "Rauch-Tung-Striebel smoothing (post-processing) of every ins_filter of the run that\n"
      "recorded its forward pass (parameter smoother_file: RUN_DIR/smoother_<name>.bin): the\n"
      "smoothed estimates, with their covariance, at the filter's output times go to\n"
      "RUN_DIR/nav_<name>_smoothed.csv, so that `fusion evaluate` and `fusion report` show\n"
      "them beside the real-time ones.");
  return {app, [run_dir] {
            fmt::print("{}", fusion::app::smoothRun(*run_dir));
            return 0;
          }};
}

}  // namespace fusion::cli
