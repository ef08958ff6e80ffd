// `fusion timing LOG`: a GNSS receiver's velocity lag and the IMU's time offset, from a drive.
#include <fmt/core.h>

#include <memory>

#include "calibrate.hpp"
#include "command.hpp"
#include "fusion/runtime/component.hpp"

namespace fusion::cli {

Command addTiming(CLI::App& parent) {
  struct Args {
    std::string log_dir, imu = "imu.csv", gnss = "gnss.csv";
    double min_speed_mps = 3.0;
  };
  auto a = std::make_shared<Args>();
  CLI::App* app = parent.add_subcommand(
      "timing", "a GNSS receiver's velocity lag and the IMU's time offset, from a drive");
  app->add_option("LOG", a->log_dir, "a sensor-log folder of a vehicle that drives and turns")
      ->required()
      ->check(existingDirectory());
  app->add_option("--imu", a->imu, "the IMU file of LOG (default imu.csv)")->type_name("FILE");
  app->add_option("--gnss", a->gnss, "the GNSS file of LOG (default gnss.csv)")->type_name("FILE");
  app->add_option("--min-speed", a->min_speed_mps,
                  "only fixes at least this fast give a course and a velocity lag (default 3 m/s,\n"
                  "a car; a walker: about 0.8)")
      ->type_name("M/S")
      ->check(CLI::Range(0.1, 100.0));
  app->footer(
      "Measures what the filter needs to know about time and no datasheet states\n"
      "(core/nav/gnss_timing.hpp):\n"
      "  - how much the GNSS receiver's velocity lags its own positions (a velocity filter\n"
      "    inside the receiver): the velocity stamped t + lag against the differences of the\n"
      "    positions around t; compensate with the ins_filter's gnss_velocity_delay_s;\n"
      "  - how late the IMU's stamps are against the positions: the course change between\n"
      "    fixes against the gyro integrated about the vertical (the mean specific force's\n"
      "    direction, so no mounting is needed); compensate with the imu driver's\n"
      "    time_offset_s (or the gnss driver's).\n"
      "Prints each with the residual before and after the shift, the gyro's bias and scale\n"
      "about the vertical, and the settings to make. Exit 3 when either lag cannot be\n"
      "determined (too few moving fixes, no turns, the best shift at the edge of +-0.4 s),\n"
      "with the reason.");
  return {app, [a] {
            bool ok = false;
            fmt::print("{}",
                       fusion::app::timing(a->log_dir, a->imu, a->gnss, &ok, a->min_speed_mps));
            return ok ? 0 : fusion::runtime::kExitProblems;
          }};
}

}  // namespace fusion::cli
