// `fusion allan LOG --out FILE`: noise parameters of a static IMU log, by Allan variance.
#include <fmt/core.h>

#include <memory>

#include "calibrate.hpp"
#include "command.hpp"

namespace fusion::cli {

Command addAllan(CLI::App& parent) {
  struct Args {
    std::string log_dir, out;
  };
  auto a = std::make_shared<Args>();
  CLI::App* app =
      parent.add_subcommand("allan", "noise parameters of a static IMU log, by Allan variance");
  app->add_option("LOG", a->log_dir, "a sensor-log folder with imu.csv, at rest")
      ->required()
      ->check(existingDirectory());
  app->add_option("--out", a->out, "the noise-parameter file to write")
      ->type_name("FILE")
      ->required();
  app->footer(
      "Allan deviation of every axis of a static IMU log (LOG/imu.csv, minutes to hours at\n"
      "rest), written to LOG/allan.csv, and the noise fit (white noise N + Gauss-Markov bias\n"
      "sigma, tau; and the datasheet bias instability B = min / 0.664) written to FILE as the\n"
      "ins_filter's noise parameters (the largest axis of each sensor).");
  return {app, [a] {
            fmt::print("{}", fusion::app::allan(a->log_dir, a->out));
            return 0;
          }};
}

}  // namespace fusion::cli
