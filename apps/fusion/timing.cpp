// `fusion timing LOG`: a GNSS receiver's velocity lag and the IMU's time offset, from a drive.
#include <cmath>
#include <filesystem>
#include <iomanip>
#include <sstream>

#include "calibrate.hpp"
#include "fusion/nav/gnss_timing.hpp"
#include "fusion/nav/wgs84.hpp"
#include "fusion/sensorlog/csv.hpp"

namespace fusion::app {

namespace fs = std::filesystem;
using nav::Vec3;
using sensorlog::CsvReader;
using sensorlog::Row;

std::string timing(const std::string& log_dir, const std::string& imu_file,
                   const std::string& gnss_file, bool* ok, double min_speed_mps) {
  const fs::path dir(log_dir);
  std::vector<nav::TimingImuSample> imu;
  {
    CsvReader r((dir / imu_file).string(), {"gyro_x_radps", "gyro_y_radps", "gyro_z_radps",
                                            "accel_x_mps2", "accel_y_mps2", "accel_z_mps2"});
    Row row;
    while (r.next(row)) {
      if (!imu.empty() && row.t_ns == imu.back().t_ns) continue;  // a repeated stamp
      imu.push_back({row.t_ns, Vec3(row.values[0], row.values[1], row.values[2]),
                     Vec3(row.values[3], row.values[4], row.values[5])});
    }
  }
  std::vector<nav::TimingFix> fixes;
  {
    CsvReader r((dir / gnss_file).string(),
                {"lat_deg", "lon_deg", "alt_m", "vel_n_mps", "vel_e_mps", "vel_d_mps"});
    Row row;
    nav::wgs84::Geodetic origin{};
    while (r.next(row)) {
      const nav::wgs84::Geodetic g =
          nav::wgs84::fromDegrees(row.values[0], row.values[1], row.values[2]);
      if (!std::isfinite(g.lat_rad) || !std::isfinite(g.lon_rad) || !std::isfinite(g.h_m)) continue;
      if (!fixes.empty() && row.t_ns == fixes.back().t_ns) continue;
      if (fixes.empty()) origin = g;
      fixes.push_back({row.t_ns, nav::wgs84::geodeticToNed(g, origin),
                       Vec3(row.values[3], row.values[4], row.values[5])});
    }
  }
  nav::GnssTimingConfig config;
  config.min_speed_mps = min_speed_mps;
  const nav::GnssTimingResult t = nav::estimateGnssTiming(imu, fixes, config);
  std::ostringstream o;
  o << std::fixed;
  o << "timing of " << log_dir << ": " << imu.size() << " IMU samples (" << imu_file << "), "
    << fixes.size() << " fixes (" << gnss_file << "), shifts searched within +-"
    << std::setprecision(2) << config.search_s << " s, fixes from " << std::setprecision(1)
    << config.min_speed_mps << " m/s\n";
  const nav::TimingFit& v = t.velocity_lag;
  if (v.valid) {
    o << std::setprecision(3) << "  GNSS velocity lags its positions by " << v.lag_s
      << " s: the velocity against the positions' differences " << std::setprecision(3)
      << v.rms_at_zero << " -> " << v.rms_at_lag << " m/s RMS over " << v.samples
      << " differences\n    set in the ins_filter: gnss_velocity_delay_s: " << std::setprecision(3)
      << std::max(0.0, v.lag_s)
      << (v.lag_s < 0 ? "  (the velocity leads its positions: not compensated, check the "
                        "receiver's stamps)"
                      : "")
      << "\n";
  } else {
    o << "  GNSS velocity lag: not determined: " << v.why << "\n";
  }
  const nav::TimingFit& m = t.imu_offset;
  if (m.valid) {
    const double deg = 180.0 / nav::kPi;
    const bool none = std::abs(m.lag_s) < 0.5 * config.step_s;
    o << std::setprecision(3) << "  IMU stamps are " << std::abs(m.lag_s) << " s "
      << (none           ? "off (within the search step)"
          : m.lag_s >= 0 ? "late"
                         : "early")
      << " against the GNSS positions: the course change against the gyro about the vertical "
      << std::setprecision(3) << m.rms_at_zero * deg << " -> " << m.rms_at_lag * deg
      << " deg RMS over " << m.samples << " differences (" << std::setprecision(0)
      << t.turn_used_rad * deg << " deg of turns); gyro about the vertical: bias "
      << std::setprecision(4) << t.gyro_vertical_bias_radps * deg << " deg/s, scale "
      << std::setprecision(4) << t.gyro_vertical_scale << "\n";
    if (none)
      o << "    nothing to change\n";
    else
      o << "    add " << std::setprecision(3) << -m.lag_s
        << " s to the imu driver's time_offset_s (or " << m.lag_s << " s to the gnss driver's)\n";
  } else {
    o << "  IMU offset: not determined: " << m.why << "\n";
  }
  *ok = v.valid && m.valid;
  return o.str();
}

}  // namespace fusion::app
