#pragma once
// The nav_now component's description (nav_now_spec.cpp), apart from the component itself.

#include "fusion/runtime/component.hpp"

namespace fusion::components::nav_now {

/// Parameters and topics, for validation, `fusion components` and the README.
runtime::ComponentSpec describe();

}  // namespace fusion::components::nav_now
