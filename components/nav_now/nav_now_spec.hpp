#pragma once
// The nav_now component's description (nav_now_spec.cpp), apart from the component itself.

#include <string>

#include "fusion/runtime/component.hpp"
#include "fusion/runtime/launch.hpp"

namespace fusion::components::nav_now {

/// Parameters and topics, for validation, `fusion components` and the README.
runtime::ComponentSpec describe();
/// The ins_filter whose noise model the fused covariance of instance `self` has: the publisher of
/// its `fused` topic if that is an ins_filter, or the first local of the integration_filter that
/// publishes it (its name in *filter_name); nullptr when neither.
const runtime::Params* fusedFilterParams(const runtime::LaunchConfig& cfg, const std::string& self,
                                         std::string* filter_name);
/// The IMU clock offset of `inst`: its own imu_clock_offset_s when set, else that of the
/// synchronizer reading the same IMU topic (0 without one).
double imuClockOffset(const runtime::LaunchConfig& cfg, const std::string& inst);

}  // namespace fusion::components::nav_now
