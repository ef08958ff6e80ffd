// The ahrs component's description: its parameters and topics (ahrs.cpp is the component).
#include "ahrs_spec.hpp"

namespace fusion::components::ahrs {

using nav::AhrsConfig;
using runtime::ComponentSpec;
using runtime::Direction;
using runtime::ParamSpec;
using runtime::QosRole;

namespace {
constexpr double kDeg = nav::kDegToRad;
}  // namespace

const std::vector<NumericParam>& numericParams() {
  static const std::vector<NumericParam> p = {
      {"tilt_time_constant_s", &AhrsConfig::tilt_time_constant_s, 0.01, 1e4, 1, "s",
       "time constant of the accelerometer's tilt correction"},
      {"heading_time_constant_s", &AhrsConfig::heading_time_constant_s, 0.01, 1e4, 1, "s",
       "time constant of the magnetometer's heading correction"},
      {"bias_time_constant_s", &AhrsConfig::bias_time_constant_s, 0.1, 1e5, 1, "s",
       "convergence time of the gyro bias learnt from the corrections in motion"},
      {"declination_deg", &AhrsConfig::declination_rad, -180, 180, kDeg, "deg",
       "magnetic declination, east positive (true heading = magnetic + declination)"},
      {"initial_heading_deg", &AhrsConfig::initial_heading_rad, -180, 180, kDeg, "deg",
       "use_magnetometer false: the heading at the start"},
      {"accel_rejection_deg", &AhrsConfig::accel_rejection_rad, 0, 180, kDeg, "deg",
       "accelerometer not used when its up direction is further from the predicted one"},
      {"accel_magnitude_tolerance_mps2", &AhrsConfig::accel_magnitude_tolerance_mps2, 0, 1e3, 1,
       "m/s^2", "accelerometer not used when | |f| - g | exceeds this"},
      {"accel_recovery_s", &AhrsConfig::accel_recovery_s, 0, 1e4, 1, "s",
       "rejected this long: a calm sample (see the next) re-levels whatever its angle"},
      {"accel_recovery_tolerance_mps2", &AhrsConfig::accel_recovery_tolerance_mps2, 0, 1e3, 1,
       "m/s^2", "| |f| - g | of a sample that may end a rejection"},
      {"mag_rejection_deg", &AhrsConfig::mag_rejection_rad, 0, 180, kDeg, "deg",
       "a clean field's heading innovation beyond this (or 3 sigma) is not used"},
      {"mag_recovery_s", &AhrsConfig::mag_recovery_s, 0, 1e4, 1, "s",
       "a clean field rejected by its innovation this long resets the heading"},
      {"field_reference_uT", &AhrsConfig::field_reference_uT, 0, 1e4, 1, "uT",
       "the undisturbed field magnitude; 0: learnt over field_learning_s"},
      {"inclination_reference_deg", &AhrsConfig::inclination_reference_rad, -90, 90, kDeg, "deg",
       "the undisturbed inclination (positive down); used when field_reference_uT > 0"},
      {"field_learning_s", &AhrsConfig::field_learning_s, 0, 1e4, 1, "s",
       "magnetometer time after the start over which the reference is averaged"},
      {"field_magnitude_tolerance_percent", &AhrsConfig::field_magnitude_tolerance_fraction, 0, 1e3,
       0.01, "%", "field magnitude further from the reference: disturbed, heading held"},
      {"field_inclination_tolerance_deg", &AhrsConfig::field_inclination_tolerance_rad, 0, 180,
       kDeg, "deg", "inclination further from the reference: disturbed, heading held"},
      {"stationary_rate_dps", &AhrsConfig::stationary_rate_radps, 0, 1e3, kDeg, "deg/s",
       "at rest: the low-passed rate stays within this of its value when the rest began"},
      {"stationary_time_s", &AhrsConfig::stationary_time_s, 0, 1e4, 1, "s",
       "at rest this long: the gyro bias follows the measured rate"},
      {"stationary_bias_time_constant_s", &AhrsConfig::stationary_bias_time_constant_s, 0.01, 1e4,
       1, "s", "time constant of the bias at rest (after the first rest's mean)"},
      {"max_bias_dps", &AhrsConfig::max_bias_radps, 0, 1e3, kDeg, "deg/s",
       "largest gyro bias per axis (the estimate is clipped; a faster rest is motion)"},
      {"gyro_noise_dps_per_rthz", &AhrsConfig::gyro_noise_radps_per_rthz, 0, 100, kDeg,
       "deg/s/sqrt(Hz)", "gyro angle random walk (variances)"},
      {"gyro_bias_initial_std_dps", &AhrsConfig::gyro_bias_initial_std_radps, 0, 100, kDeg, "deg/s",
       "gyro bias uncertainty before any estimate (variances)"},
      {"gyro_bias_std_dps", &AhrsConfig::gyro_bias_std_radps, 0, 100, kDeg, "deg/s",
       "residual gyro bias once estimated: bias instability (variances, drift while held)"},
      {"accel_noise_mps2", &AhrsConfig::accel_noise_mps2, 1e-6, 1e3, 1, "m/s^2",
       "accelerometer noise per sample, vibration included"},
      {"mag_noise_uT", &AhrsConfig::mag_noise_uT, 1e-6, 1e4, 1, "uT",
       "magnetometer noise per sample"},
  };
  return p;
}

ComponentSpec describe() {
  ComponentSpec s;
  s.summary =
      "attitude and heading reference: gyro-propagated attitude, accelerometer and "
      "magnetometer corrections with disturbance rejection, gyro bias";
  const AhrsConfig d;
  for (const auto& n : numericParams())
    s.params.push_back(ParamSpec::Double(n.name, d.*n.field / n.scale)
                           .range(n.lo, n.hi)
                           .withUnit(n.unit)
                           .doc(n.doc));
  s.params.push_back(ParamSpec::Bool("use_magnetometer", true)
                         .doc("false: 6-axis, the heading from the gyros alone"));
  s.params.push_back(ParamSpec::Double("not_initialized_warning_s", 10)
                         .range(0, 1e5)
                         .withUnit("s")
                         .doc("IMU data time without an attitude before it is a problem"));
  s.params.push_back(ParamSpec::Double("disturbance_warning_s", 10)
                         .range(0, 1e5)
                         .withUnit("s")
                         .doc("a magnetic disturbance this long is warned (and its end)"));
  s.topics = {
      {"in", Direction::kSubscribe, runtime::WireTraits<msg::SyncedBatch>::name, "sync",
       QosRole::kSensor, "ordered IMU and magnetometer samples"},
      {"out", Direction::kPublish, runtime::WireTraits<msg::Heading>::name, "{instance}/heading",
       QosRole::kEstimate, "true heading, roll, pitch and variances at every IMU sample"},
  };
  return s;
}

}  // namespace fusion::components::ahrs
