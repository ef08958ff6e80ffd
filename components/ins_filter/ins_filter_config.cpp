// The ins_filter's parameters as the typed configuration of its core unit (ins::LocalFilter),
// and the fusion-reset master it waits for: the one place that reads the parameters' names.
#include <algorithm>
#include <cmath>

#include "../common/imu_noise.hpp"
#include "fusion/estimation/status.hpp"
#include "ins_filter_spec.hpp"

namespace fusion::components::ins_filter {
namespace {
constexpr double kDeg = nav::kDegToRad;
}  // namespace

ins::LocalFilterConfig filterConfig(const runtime::Params& p, const std::string& name) {
  ins::LocalFilterConfig f;
  for (const auto& a : runtime::splitList(p.getString("aiding"))) {
    if (a == "gnss")
      f.use_gnss = true;
    else if (a == "gnss_raw")
      f.use_gnss_raw = true;
    else if (a == "mag")
      f.use_mag = true;
    else if (a == "nhc")
      f.use_nhc = true;
    else if (!a.empty())
      throw estimation::ConfigError(name + ".parameters.aiding",
                                    "unknown aiding (known: gnss, gnss_raw, mag, nhc)", a);
  }
  if (f.use_gnss && f.use_gnss_raw)
    throw estimation::ConfigError(name + ".parameters.aiding",
                                  "gnss and gnss_raw are the same receiver's information twice "
                                  "(its fixes are made from its raw measurements): choose one",
                                  p.getString("aiding"));
  f.tight_coupling.elevation_mask_rad = p.getDouble("raw_elevation_mask_deg") * kDeg;
  f.tight_coupling.use_range_rates = p.getBool("raw_range_rates");
  f.tight_coupling.clock_noise.phase_psd_m2ps = p.getDouble("clock_phase_psd_m2ps");
  f.tight_coupling.clock_noise.frequency_psd_m2ps3 = p.getDouble("clock_frequency_psd_m2ps3");
  nav::InsEkfConfig& c = f.ekf;
  c.beta = p.getDouble("beta");
  c.noise = imuNoise([&](const char* k) { return p.getDouble(k); });
  c.initial = {p.getDouble("initial_position_sigma_m"),
               p.getDouble("initial_velocity_sigma_mps"),
               p.getDouble("initial_tilt_sigma_rad"),
               p.getDouble("initial_heading_sigma_rad"),
               p.getDouble("initial_gyro_bias_sigma_dps") * kDeg,
               p.getDouble("initial_accel_bias_sigma_mps2")};
  const auto& l = p.getDoubleList("lever_arm_m");
  c.lever_arm_b = nav::Vec3(l[0], l[1], l[2]);
  c.gate_probability = p.getDouble("gate_probability");
  c.max_consecutive_rejections = static_cast<int>(p.getInt("max_consecutive_rejections"));
  c.heading_rejections_to_reset = static_cast<int>(p.getInt("heading_rejections_to_reset"));
  f.frozen_speed_mps = p.getDouble("frozen_speed_mps");
  f.nhc_sigma_mps = p.getDouble("nhc_sigma_mps");
  f.nhc_vertical_sigma_mps = p.getDouble("nhc_vertical_sigma_mps") > 0
                                 ? p.getDouble("nhc_vertical_sigma_mps")
                                 : f.nhc_sigma_mps;
  f.nhc_period_ns = std::llround(1e9 / p.getDouble("nhc_rate_hz"));
  f.publish_period_ns = std::llround(1e9 / p.getDouble("publish_rate_hz"));
  f.gnss_position_std_floor_m = p.getDouble("gnss_position_std_floor_m");
  f.gnss_velocity_std_floor_mps = p.getDouble("gnss_velocity_std_floor_mps");
  f.gnss_velocity_delay_ns = std::llround(p.getDouble("gnss_velocity_delay_s") * 1e9);
  f.declination_rad = p.getDouble("declination_deg") * kDeg;
  f.mag_heading_variance_rad2 = std::pow(p.getDouble("mag_heading_std_deg") * kDeg, 2);
  f.aiding_timeout_ns = std::llround(p.getDouble("aiding_timeout_s") * 1e9);
  f.max_imu_gap_s = p.getDouble("max_imu_gap_s");
  f.imu_gap_accel_std_mps2 = p.getDouble("imu_gap_accel_std_mps2");
  f.imu_gap_rate_std_radps = p.getDouble("imu_gap_rate_std_dps") * kDeg;
  f.field.magnitude_tolerance_fraction =
      p.getDouble("mag_field_magnitude_tolerance_percent") / 100.0;
  f.field.inclination_tolerance_rad = p.getDouble("mag_inclination_tolerance_deg") * kDeg;
  f.field.min_field = p.getDoubleList("mag_field_bounds_uT")[0];
  f.field.max_field = p.getDoubleList("mag_field_bounds_uT")[1];
  f.field.learn_samples = 50;  // when the alignment gave no reference
  nav::AlignmentConfig& ac = f.alignment;
  const std::string hs = p.getString("heading_source");
  ac.heading_source = hs == "mag"     ? nav::HeadingSource::kMagnetometer
                      : hs == "param" ? nav::HeadingSource::kGiven
                                      : nav::HeadingSource::kGnssCourse;
  ac.given_heading_rad = p.getDouble("initial_heading_deg") * kDeg;
  ac.declination_rad = f.declination_rad;
  ac.still_s = p.getDouble("alignment_s");
  ac.block_s = p.getDouble("still_block_s");
  ac.still_max_mean_rate_radps = p.getDouble("still_max_mean_rate_radps");
  ac.still_max_gravity_offset_mps2 = p.getDouble("still_max_gravity_offset_mps2");
  ac.still_max_accel_spread_mps2 = p.getDouble("still_max_accel_spread_mps2");
  ac.still_max_rate_spread_radps = p.getDouble("still_max_rate_spread_radps");
  ac.moving_speed_mps = p.getDouble("still_max_gnss_speed_mps");
  ac.course_speed_mps = p.getDouble("course_speed_mps");
  ac.tilt_sigma_rad = c.initial.tilt_rad;
  ac.heading_sigma_rad = c.initial.heading_rad;
  ac.lever_arm_b = c.lever_arm_b;
  if (p.getString("position_source") == "param")
    f.given_position = nav::wgs84::fromDegrees(p.getDouble("initial_latitude_deg"),
                                               p.getDouble("initial_longitude_deg"),
                                               p.getDouble("initial_height_m"));
  return f;
}

int64_t fusionResetMasterPeriod(const runtime::LaunchConfig& cfg, const std::string& inst) {
  for (const auto& [name, cc] : cfg.components) {
    if (cc.type != "integration_filter") continue;
    const auto locals = runtime::splitList(cc.params.getString("locals"));
    if (std::find(locals.begin(), locals.end(), inst) == locals.end()) continue;
    if (cc.params.getString("mode") == "fusion_reset")
      return std::llround(1e9 / cc.params.getDouble("rate_hz"));
  }
  return 0;
}

}  // namespace fusion::components::ins_filter
