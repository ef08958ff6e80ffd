// `fusion calibrate gyro|accel|mag LOG --out FILE`: a calibration file the drivers read.
#include <fmt/core.h>

#include <memory>

#include "calibrate.hpp"
#include "command.hpp"

namespace fusion::cli {

Command addCalibrate(CLI::App& parent) {
  auto o = std::make_shared<fusion::app::CalibrateOptions>();
  CLI::App* app =
      parent.add_subcommand("calibrate", "a calibration file the drivers read (calibration_file)");
  app->add_option("KIND", o->kind, "gyro, accel or mag")
      ->required()
      ->check(CLI::IsMember({"gyro", "accel", "mag"}));
  app->add_option("LOG", o->log_dir, "a sensor-log folder")->required()->check(existingDirectory());
  app->add_option("--out", o->out, "the calibration file to write")->type_name("FILE")->required();
  CLI::Option* temperature = app->add_flag(
      "--temperature", o->temperature,
      "gyro, accel: also the temperature coefficient a_T (LOG/imu.csv needs temperature_c,\n"
      "and the log a sweep of at least 1 degC), around --reference-c");
  o->reference_temperature_c = 25.0;
  app->add_option("--reference-c", o->reference_temperature_c,
                  "the temperature (degC) the coefficient is taken around (default 25)")
      ->type_name("T")
      ->needs(temperature);
  CLI::Option* field =
      app->add_option("--field-ut", o->field_uT,
                      "mag: the field magnitude |B| (uT) to fit onto (default: the samples' mean)")
          ->type_name("B")
          ->check(positive());
  app->footer(
      "Least-squares calibration from a sensor-log folder LOG (docs/formats/sensor-log.md,\n"
      "\"Calibration input\"), written as the driver's calibration block plus a `report` with\n"
      "the standard deviation of every parameter and the residuals. Give FILE to the driver as\n"
      "`calibration_file`.\n"
      "  gyro, accel  LOG/imu.csv (the driver's output with no calibration) and LOG/table.csv\n"
      "               (t_ns,end_ns,x,y,z: the true rate in rad/s or specific force in m/s^2,\n"
      "               sensor frame, per window): truth = S raw - bias over every sample in a\n"
      "               window.\n"
      "  mag          LOG/mag.csv turned through many orientations: ellipsoid fit (hard and\n"
      "               soft iron) onto |B| = --field-ut.\n"
      "Refuses, saying what is missing: a log too short, an axis the manoeuvre did not excite,\n"
      "a temperature that did not vary, orientations that do not cover the sphere.");
  return {app, [o, temperature, field] {
            if (o->kind == "mag" && temperature->count() > 0)
              throw UsageError("--temperature applies to gyro and accel, not mag");
            if (o->kind != "mag" && field->count() > 0)
              throw UsageError("--field-ut applies to mag, not " + o->kind);
            fmt::print("{}", fusion::app::calibrate(*o));
            return 0;
          }};
}

}  // namespace fusion::cli
