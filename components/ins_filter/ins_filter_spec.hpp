#pragma once
// The ins_filter's description (ins_filter_spec.cpp) and its parameters read into the core unit's
// configuration (ins_filter_config.cpp), apart from the component itself.

#include <string>
#include <vector>

#include "fusion/ins/local_filter.hpp"
#include "fusion/runtime/component.hpp"
#include "fusion/runtime/launch.hpp"

namespace fusion::components::ins_filter {

/// Parameters, topics and the topics read by name (a rejoining local reads its masters' nav).
runtime::ComponentSpec describe();
/// The integration_filters of `cfg` that list `inst` as a local.
std::vector<std::string> mastersOf(const runtime::LaunchConfig& cfg, const std::string& inst);

/// The parameters of instance `name` as its filter's configuration (ins_filter_config.cpp); the
/// fusion-reset master and the rejoin are set by the component. Throws ConfigError for an
/// unknown or contradictory `aiding`.
ins::LocalFilterConfig filterConfig(const runtime::Params& p, const std::string& name);
/// The period of the integration_filter in fusion_reset mode of `cfg` that lists `inst` (0: none).
int64_t fusionResetMasterPeriod(const runtime::LaunchConfig& cfg, const std::string& inst);

}  // namespace fusion::components::ins_filter
