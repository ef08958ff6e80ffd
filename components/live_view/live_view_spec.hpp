#pragma once
// live_view's description (live_view_spec.cpp): its parameters, the topics it watches and the
// rule of a secured vehicle; live_view.cpp is the component.
#include <string>
#include <vector>

#include "fusion/runtime/component.hpp"
#include "fusion/runtime/launch.hpp"

namespace fusion::components::live_view {

runtime::ComponentSpec describe();

/// A watched topic: its resolved name, wire type and QoS.
struct Watched {
  std::string topic, type;
  runtime::QosSettings qos;
  bool heartbeat = false;
};
/// What `topics` names: every topic a component of the file publishes, and every component's
/// heartbeat (for "all"), or the listed ones (each must be published in the file).
std::vector<Watched> watchedTopics(const runtime::LaunchConfig& cfg, const std::string& inst);

}  // namespace fusion::components::live_view
