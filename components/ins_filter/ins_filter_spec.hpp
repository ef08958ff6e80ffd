#pragma once
// The ins_filter's description (ins_filter_spec.cpp), apart from the component itself.

#include <string>
#include <vector>

#include "fusion/runtime/component.hpp"
#include "fusion/runtime/launch.hpp"

namespace fusion::components::ins_filter {

/// Parameters, topics and the topics read by name (a rejoining local reads its masters' nav).
runtime::ComponentSpec describe();
/// The integration_filters of `cfg` that list `inst` as a local.
std::vector<std::string> mastersOf(const runtime::LaunchConfig& cfg, const std::string& inst);

}  // namespace fusion::components::ins_filter
