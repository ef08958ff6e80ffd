#pragma once
// The IMU noise parameters of an INS, one definition for every component that propagates an INS
// covariance (ins_filter, nav_now): names, units, ranges and meaning, and the nav::InsNoise they
// give.
#include <functional>
#include <vector>

#include "fusion/nav/ins_ekf.hpp"
#include "fusion/runtime/schema.hpp"

namespace fusion::components {

/// gyro_noise_density_dps_rthz, accel_noise_density_mps2_rthz,
/// gyro_bias_random_walk_dps_per_s_rthz, accel_bias_random_walk_mps2_per_s_rthz,
/// gyro_bias_instability_dps, accel_bias_instability_mps2, bias_tau_s. `note` is appended to
/// each description (e.g. where a default comes from).
std::vector<runtime::ParamSpec> imuNoiseParams(const std::string& note = "");
/// The names, in that order.
const std::vector<const char*>& imuNoiseParamNames();
/// The noise model from those parameters; value(name) returns each one's value.
nav::InsNoise imuNoise(const std::function<double(const char*)>& value);

}  // namespace fusion::components
