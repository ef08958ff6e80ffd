// The ins_filter's description: its parameters (with the old names it refuses), its topics and the
// master topics it reads when it rejoins. Used for validation, `fusion components` and its README;
// ins_filter.cpp is the component.
#include "ins_filter_spec.hpp"

#include <algorithm>

#include "../common/imu_noise.hpp"
#include "fusion/runtime/wire_types.hpp"

namespace fusion::components::ins_filter {

using runtime::ComponentSpec;
using runtime::Direction;
using runtime::ParamSpec;
using runtime::QosRole;

ComponentSpec describe() {
  ComponentSpec s;
  s.summary = "strapdown INS + error-state EKF aided by GNSS and/or magnetometer heading";
  s.params = {
      ParamSpec::String("aiding", "gnss")
          .doc("comma-separated aiding: gnss (fixes), gnss_raw (tightly coupled: pseudoranges "
               "and range rates, with the receiver clock as two more states), mag (heading), "
               "nhc (ground vehicle: no sideways or vertical body velocity)"),
      ParamSpec::Double("raw_elevation_mask_deg", 10.0)
          .range(0, 90)
          .withUnit("deg")
          .doc("gnss_raw: satellites below this elevation (at the filter's position) are not "
               "fused"),
      ParamSpec::Bool("raw_range_rates", true)
          .doc("gnss_raw: fuse the Doppler range rates too (velocity and clock drift)"),
      ParamSpec::Double("clock_phase_psd_m2ps", 0.01)
          .range(1e-9, 1e6)
          .withUnit("m^2/s")
          .doc("gnss_raw: receiver clock white phase noise density S_phi (TCXO about 0.01)"),
      ParamSpec::Double("clock_frequency_psd_m2ps3", 0.04)
          .range(1e-9, 1e6)
          .withUnit("m^2/s^3")
          .doc("gnss_raw: receiver clock frequency random walk density S_f (TCXO about 0.04)"),
      ParamSpec::Double("raw_variance_scale", 1.0)
          .range(1e-4, 1e4)
          .doc("gnss_raw: factor on the driver's a-priori pseudorange and range-rate variances "
               "(the rinex driver's include the broadcast URA, a bound)"),
      ParamSpec::Double("nhc_sigma_mps", 0.1)
          .range(1e-4, 100)
          .withUnit("m/s")
          .doc("standard deviation of the non-holonomic constraint: the body's sideways "
               "velocity, and its vertical one unless nhc_vertical_sigma_mps is set"),
      ParamSpec::Double("nhc_vertical_sigma_mps", 0)
          .range(0, 100)
          .withUnit("m/s")
          .doc("standard deviation of the constraint on the body's vertical velocity, when it "
               "differs from the sideways one (a roof-mounted IMU sways sideways in turns; its "
               "vertical velocity stays small, and constrains the pitch in a GNSS outage); 0 = "
               "nhc_sigma_mps"),
      ParamSpec::Double("nhc_rate_hz", 10)
          .range(0.1, 1000)
          .withUnit("Hz")
          .doc("rate of the non-holonomic constraint (on IMU sample times)"),
      ParamSpec::Double("beta", 1.0)
          .range(1e-6, 1.0)
          .doc("information share: noise and initial covariance x 1/beta"),
      ParamSpec::Double("alignment_s", 10.0)
          .range(0.1, 3600)
          .withUnit("s")
          .doc("heading_source mag or param: align at rest after a still run this long"),
      ParamSpec::Double("still_block_s", 1.0)
          .range(0.05, 60)
          .withUnit("s")
          .doc("stillness is judged on blocks of IMU data this long (means and spreads), so "
               "that engine vibration does not hide a parked vehicle"),
      ParamSpec::Double("still_max_mean_rate_radps", 0.02)
          .range(0, 10)
          .withUnit("rad/s")
          .doc("a still block's mean angular rate is below this"),
      ParamSpec::Double("still_max_gravity_offset_mps2", 0.3)
          .range(0, 100)
          .withUnit("m/s^2")
          .doc("a still block's mean specific force is within this of gravity"),
      ParamSpec::Double("still_max_accel_spread_mps2", 3.0)
          .range(0, 1000)
          .withUnit("m/s^2")
          .doc("a still block's specific force varies (RMS about its mean) less than this: "
               "vibration up to it is still"),
      ParamSpec::Double("still_max_rate_spread_radps", 0.5)
          .range(0, 100)
          .withUnit("rad/s")
          .doc("a still block's angular rate varies (RMS about its mean) less than this"),
      ParamSpec::Double("still_max_gnss_speed_mps", 0.5)
          .range(0, 100)
          .withUnit("m/s")
          .doc("a block with a GNSS fix faster than this is not still (an IMU cannot tell rest "
               "from constant velocity)"),
      ParamSpec::String("heading_source", "mag")
          .oneOf({"mag", "param", "gnss_course"})
          .doc("initial heading: tilt-compensated magnetometer, initial_heading_deg, or the GNSS "
               "course once moving (a ground vehicle without a magnetometer)"),
      ParamSpec::Double("course_speed_mps", 1.0)
          .range(0.1, 100)
          .withUnit("m/s")
          .doc("gnss_course: align at the first fix this fast, heading = course (sigma: the "
               "fix's velocity sigma / speed); tilt from the last still run carried by the "
               "gyros, or in motion from the GNSS acceleration, whichever is more certain"),
      ParamSpec::Double("initial_heading_deg", 0.0)
          .range(-360, 360)
          .withUnit("deg")
          .doc("initial heading when heading_source = param"),
      ParamSpec::Double("declination_deg", 0.0)
          .range(-180, 180)
          .withUnit("deg")
          .doc("magnetic declination (east positive)"),
      ParamSpec::Double("mag_heading_std_deg", 2.0)
          .range(1e-3, 180)
          .withUnit("deg")
          .doc("standard deviation of a magnetometer heading"),
      ParamSpec::DoubleList("mag_field_bounds_uT", {20, 80})
          .size(2)
          .range(0, 1e4)
          .withUnit("uT")
          .doc("a magnetometer sample outside [min, max] field norm is disturbed: rejected"),
      ParamSpec::Double("mag_field_magnitude_tolerance_percent", 5.0)
          .range(0, 1e5)
          .withUnit("%")
          .doc("a magnetometer sample whose field magnitude is off the reference by more is "
               "disturbed: rejected (reference: the alignment's mean field, or the first 50 "
               "samples after alignment)"),
      ParamSpec::Double("mag_inclination_tolerance_deg", 3.0)
          .range(0, 180)
          .withUnit("deg")
          .doc("a magnetometer sample whose inclination is off the reference's by more is "
               "disturbed: rejected"),
      ParamSpec::String("noise_file", "")
          .mergesParameters()
          .doc("a file of this filter's IMU noise parameters (`fusion allan`): each key as if "
               "set here; a key set in both places is an error"),
      ParamSpec::Double("initial_position_sigma_m", 5)
          .range(0, 1e7)
          .withUnit("m")
          .doc("initial standard deviation of each position axis"),
      ParamSpec::Double("initial_velocity_sigma_mps", 0.5)
          .range(0, 1e4)
          .withUnit("m/s")
          .doc("initial standard deviation of each velocity axis"),
      ParamSpec::Double("initial_tilt_sigma_rad", 0.02)
          .range(0, 4)
          .withUnit("rad")
          .doc("initial standard deviation of roll and of pitch"),
      ParamSpec::Double("initial_heading_sigma_rad", 0.2)
          .range(0, 4)
          .withUnit("rad")
          .doc("initial standard deviation of heading"),
      ParamSpec::Double("initial_gyro_bias_sigma_dps", 0.05)
          .range(0, 1e3)
          .withUnit("deg/s")
          .doc("initial standard deviation of each gyro bias"),
      ParamSpec::Double("initial_accel_bias_sigma_mps2", 0.1)
          .range(0, 1e3)
          .withUnit("m/s^2")
          .doc("initial standard deviation of each accelerometer bias"),
      ParamSpec::DoubleList("lever_arm_m", {0, 0, 0})
          .size(3)
          .withUnit("m")
          .doc("GNSS antenna in the body frame (FRD)"),
      ParamSpec::Double("gate_probability", 0.9999)
          .range(0.5, 1)
          .doc("chi-square gate of every update (1 = none)"),
      ParamSpec::Int("max_consecutive_rejections", 10)
          .range(1, 100000)
          .doc("reset rule: re-centre after this many rejections in a row (GNSS, NHC)"),
      ParamSpec::Int("heading_rejections_to_reset", 3000)
          .range(1, 10000000)
          .doc("the same for magnetometer headings (default: 60 s at 50 Hz): a compass that "
               "disagrees with the gyros is more likely disturbed than the heading wrong"),
      ParamSpec::Double("publish_rate_hz", 10)
          .range(0.1, 1000)
          .withUnit("Hz")
          .doc("NavState rate, on a sample-time grid"),
      ParamSpec::Double("gnss_position_std_floor_m", 0)
          .range(0, 1e3)
          .withUnit("m")
          .doc("lower bound of a fix's position standard deviation (each axis): the receiver's "
               "own can be optimistic for this filter (residual time-tag error times the speed, "
               "the lever arm's uncertainty)"),
      ParamSpec::Double("gnss_velocity_std_floor_mps", 0)
          .range(0, 1e3)
          .withUnit("m/s")
          .doc("lower bound of a fix's velocity standard deviation (each axis)"),
      ParamSpec::Double("gnss_velocity_delay_s", 0)
          .range(0, 1)
          .withUnit("s")
          .doc("the receiver's velocity, stamped with its fix, is the velocity this long before "
               "(a velocity filter inside the receiver; `fusion timing` measures it): it is "
               "fused at the fix's stamp moved by the INS's own velocity change over the delay "
               "(core/nav/motion_history.hpp); 0 = the velocity is of the stamp"),
      ParamSpec::Bool("accept_resets", true)
          .doc("take the master's fusion resets (false for the centralized baseline). Only an "
               "integration_filter in fusion_reset mode that lists this filter in the launch "
               "file is heard: the filter then waits at each of its grid times for its command "
               "and applies a reset at exactly that time"),
      ParamSpec::Double("master_timeout_s", 5.0)
          .range(0.01, 3600)
          .withUnit("s")
          .doc("fusion-reset mode: wall time to wait for the master's command for a grid time "
               "before going on without resets (a dead master); waiting again once a command "
               "comes"),
      ParamSpec::Double("frozen_speed_mps", 0.5)
          .range(0, 1000)
          .withUnit("m/s")
          .doc("a GNSS fix equal to the previous one is frozen (rejected) while the estimated "
               "speed exceeds this"),
      ParamSpec::Double("aiding_timeout_s", 2.0)
          .range(0.01, 3600)
          .withUnit("s")
          .doc("an aiding sensor (gnss, mag) without an accepted update for this long of IMU "
               "time (no samples, or all failed their checks) is reported silent on health "
               "(status degraded); the filter dead-reckons, its covariance grows"),
      ParamSpec::Double("max_imu_gap_s", 0.1)
          .range(1e-3, 60)
          .withUnit("s")
          .doc("a longer gap between IMU samples is bridged by bridgeGap: the last sample held, "
               "and the covariance of the unmeasured motion (imu_gap_motion_std) added"),
      ParamSpec::Double("imu_gap_accel_std_mps2", 2.0)
          .range(0, 1e4)
          .withUnit("m/s^2")
          .doc("during an IMU gap: standard deviation of the vehicle's unknown acceleration"),
      ParamSpec::Double("imu_gap_rate_std_dps", 10.0)
          .range(0, 1e5)
          .withUnit("deg/s")
          .doc("during an IMU gap: standard deviation of the vehicle's unknown rotation rate"),
      ParamSpec::String("smoother_file", "")
          .outputPath()
          .doc("record what an RTS smoother needs (estimate before and after every update, "
               "the transition between them) to this file, for `fusion smooth` (about 4 KB "
               "per update and per output; empty: off)"),
      ParamSpec::String("position_source", "gnss")
          .oneOf({"gnss", "param"})
          .doc("gnss: the filter starts at its first GNSS fix; param: at initial_latitude_deg, "
               "initial_longitude_deg, initial_height_m (no GNSS needed to align)"),
      ParamSpec::Double("initial_latitude_deg", 0)
          .range(-90, 90)
          .withUnit("deg")
          .doc("with position_source param: the start's WGS-84 latitude"),
      ParamSpec::Double("initial_longitude_deg", 0)
          .range(-180, 180)
          .withUnit("deg")
          .doc("with position_source param: the start's longitude"),
      ParamSpec::Double("initial_height_m", 0)
          .range(-1e4, 1e5)
          .withUnit("m")
          .doc("with position_source param: the start's ellipsoidal height"),
      ParamSpec::Bool("rejoin_from_master", true)
          .doc("when its node rejoins a running vehicle (a respawn, or --node N --rejoin) and an "
               "integration_filter lists this filter: start from the master's fused state (the "
               "federated start x = x_f, P = P_f / beta) at that estimate's instant, then catch "
               "up on the sensor stream kept since, unless the filter aligns by itself first "
               "(a vehicle that moves cannot align at rest)"),
      ParamSpec::Double("rejoin_window_s", 20.0)
          .range(0.1, 600)
          .withUnit("s")
          .doc("rejoining: the sensor stream kept (newest minus oldest stamp) while waiting for "
               "a fused estimate inside it; an older fused estimate is not used"),
  };
  for (auto& n : imuNoiseParams())
    s.params.push_back(std::move(n));
  s.removed = {{"stationary_limits",
                "replaced by still_max_gravity_offset_mps2 (its first element) and "
                "still_max_mean_rate_radps (its second), now tested on the mean of each "
                "still_block_s block rather than on every sample"},
               {"gnss_std_floor",
                "replaced by gnss_position_std_floor_m (its first element) and "
                "gnss_velocity_std_floor_mps (its second)"},
               {"initial_sigma",
                "replaced by initial_position_sigma_m, initial_velocity_sigma_mps, "
                "initial_tilt_sigma_rad, initial_heading_sigma_rad, initial_gyro_bias_sigma_dps "
                "and initial_accel_bias_sigma_mps2 (its six elements, in the same units)"},
               {"mag_disturbance_limits",
                "replaced by mag_field_magnitude_tolerance_percent (its first element, a "
                "fraction, times 100) and mag_inclination_tolerance_deg (its second)"},
               {"initial_position",
                "replaced by position_source: param with initial_latitude_deg, "
                "initial_longitude_deg and initial_height_m (its three elements)"},
               {"imu_gap_motion_std",
                "replaced by imu_gap_accel_std_mps2 (its first element) and "
                "imu_gap_rate_std_dps (its second)"}};
  s.topics = {
      {"in", Direction::kSubscribe, runtime::WireTraits<msg::SyncedBatch>::name, "sync",
       QosRole::kSensor, "ordered sensor stream"},
      {"reset", Direction::kSubscribe, runtime::WireTraits<msg::FusionCommand>::name,
       "master/reset", QosRole::kCommand, "fusion resets from the master"},
      {"nav", Direction::kPublish, runtime::WireTraits<msg::NavState>::name, "{instance}/nav",
       QosRole::kEstimate, "estimate with full covariance"},
      {"health", Direction::kPublish, runtime::WireTraits<msg::FilterHealth>::name,
       "{instance}/health", QosRole::kHealth, "innovations, NIS, gate decisions"},
  };
  s.subscribes_by_name = [](const runtime::LaunchConfig& cfg, const std::string& inst) {
    std::vector<std::string> topics;
    if (!cfg.components.at(inst).params.getBool("rejoin_from_master")) return topics;
    for (const std::string& m : mastersOf(cfg, inst))
      if (const runtime::TopicBinding* b = cfg.components.at(m).topic("nav"))
        topics.push_back(b->topic);
    return topics;
  };
  return s;
}

std::vector<std::string> mastersOf(const runtime::LaunchConfig& cfg, const std::string& inst) {
  std::vector<std::string> out;
  for (const auto& [name, cc] : cfg.components) {
    if (cc.type != "integration_filter") continue;
    const auto locals = runtime::splitList(cc.params.getString("locals"));
    if (std::find(locals.begin(), locals.end(), inst) != locals.end()) out.push_back(name);
  }
  return out;
}

}  // namespace fusion::components::ins_filter
