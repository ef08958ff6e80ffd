#pragma once
// The synchronizer component's description (synchronizer_spec.cpp), apart from the component
// itself.

#include "fusion/runtime/component.hpp"

namespace fusion::components::synchronizer {

/// Parameters and topics, for validation, `fusion components` and the README.
runtime::ComponentSpec describe();

}  // namespace fusion::components::synchronizer
