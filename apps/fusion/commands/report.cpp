// `fusion report RUN_DIR`: plots (PNG) and an HTML page of a recorded run.
#include <fmt/core.h>

#include <memory>

#include "command.hpp"
#include "report.hpp"

namespace fusion::cli {

Command addReport(CLI::App& parent) {
  struct Args {
    std::string run_dir, out;
  };
  auto a = std::make_shared<Args>();
  CLI::App* app = parent.add_subcommand(
      "report", "plots (PNG) and an HTML page of a recorded run (needs gnuplot)");
  app->add_option("RUN_DIR", a->run_dir, "a recorded run folder")
      ->required()
      ->check(existingDirectory());
  app->add_option("--out", a->out, "where to write the report (default RUN_DIR/report)")
      ->type_name("DIR");
  app->footer(
      "Draws a recorded run with gnuplot (Debian package gnuplot-nox) into DIR:\n"
      "trajectory.png (every estimator against the truth), errors_<estimator>.png (N, E, D and\n"
      "heading errors inside the estimator's own 3-sigma band; simulated runs),\n"
      "nis_<estimator>.png (NIS of every update against the chi-square 95 % bounds of its\n"
      "degrees of freedom), health.png (status of every component over time), and report.html\n"
      "showing them with the accuracy table of `fusion evaluate`. The data behind each plot is\n"
      "in DIR/data, the gnuplot script in DIR/report.gp.");
  return {app, [a] {
            fmt::print("{}", fusion::app::formatReport(fusion::app::report(a->run_dir, a->out)));
            return 0;
          }};
}

}  // namespace fusion::cli
