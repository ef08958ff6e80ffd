#pragma once
// `fusion calibrate gyro|accel|mag LOG --out FILE`, `fusion allan LOG --out FILE` and
// `fusion timing LOG`: sensor-log
// folders in, calibration / noise parameter files out, in the parameter names the drivers and
// filters read (docs/formats/sensor-log.md, "Calibration input").
//
// - gyro, accel: LOG/imu.csv (the IMU as the driver gives it with no calibration block) and
//   LOG/table.csv (t_ns, end_ns, x, y, z: the true rate in rad/s or specific force in m/s^2,
//   sensor frame, during each window). Least squares of truth = S raw - beta (- a_T (T - T_ref)
//   with --temperature) over every sample inside a window.
// - mag: LOG/mag.csv in many orientations; ellipsoid fit onto |B| = --field-ut (default: the
//   mean magnitude of the samples, so only the shape is corrected).
// - allan: LOG/imu.csv of a sensor at rest: Allan deviation of every gyro and accelerometer axis
//   (LOG/allan.csv), the noise fit, written as the ins_filter's noise parameters (the largest
//   axis: the filters take one value per sensor).
// The output file is a YAML mapping of driver parameters plus a `report` block (standard
// deviations, residuals) that the drivers ignore; a driver reads it through its
// `calibration_file` parameter. Throws std::runtime_error with what is missing or wrong; no file
// is written then.
#include <string>

namespace fusion::app {

struct CalibrateOptions {
  std::string kind;  // gyro | accel | mag
  std::string log_dir, out;
  bool temperature = false;
  double reference_temperature_c = 25.0;
  double field_uT = 0;  // mag: 0 = the samples' mean magnitude
};

/// Returns a human-readable summary (parameters with 1-sigma).
std::string calibrate(const CalibrateOptions& o);

/// Returns a summary; writes `out` (noise parameters) and LOG/allan.csv.
std::string allan(const std::string& log_dir, const std::string& out);

/// `fusion timing LOG`: the GNSS receiver's velocity lag and the IMU's time offset against the
/// receiver's positions (nav::estimateGnssTiming) from LOG/<imu_file> and LOG/<gnss_file> of a
/// moving vehicle, with the launch-file settings that compensate them. *ok is false when either
/// could not be determined (the summary says why). min_speed_mps: only fixes this fast give a
/// course (3 m/s for a car; a walker needs about 0.8).
std::string timing(const std::string& log_dir, const std::string& imu_file,
                   const std::string& gnss_file, bool* ok, double min_speed_mps = 3.0);

}  // namespace fusion::app
