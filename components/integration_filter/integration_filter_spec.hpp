#pragma once
// The integration_filter component's description (integration_filter_spec.cpp), apart from the
// component itself.

#include "fusion/runtime/component.hpp"

namespace fusion::components::integration_filter {

/// Parameters and topics, for validation, `fusion components` and the README.
runtime::ComponentSpec describe();

}  // namespace fusion::components::integration_filter
