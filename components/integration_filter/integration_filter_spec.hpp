#pragma once
// The integration_filter component's description (integration_filter_spec.cpp), apart from the
// component itself.

#include "fusion/nav/federated_master.hpp"
#include "fusion/runtime/component.hpp"

namespace fusion::components::integration_filter {

/// Parameters and topics, for validation, `fusion components` and the README.
runtime::ComponentSpec describe();
/// The parameters as the core unit's configuration (nav::FederatedMaster).
nav::FederatedMasterConfig masterConfig(const runtime::Params& p);

}  // namespace fusion::components::integration_filter
