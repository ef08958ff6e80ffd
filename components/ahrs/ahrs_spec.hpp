#pragma once
// The ahrs component's description (ahrs_spec.cpp): its parameters, most of them one field of
// nav::AhrsConfig each, and its topics. ahrs.cpp is the component.

#include <vector>

#include "fusion/nav/ahrs.hpp"
#include "fusion/runtime/component.hpp"

namespace fusion::components::ahrs {

// One row per numeric parameter: its AhrsConfig field (scaled from the parameter's unit).
struct NumericParam {
  const char* name;
  double nav::AhrsConfig::*field;
  double lo, hi, scale;
  const char* unit;
  const char* doc;
};
/// The numeric parameters, one row each.
const std::vector<NumericParam>& numericParams();
/// Parameters and topics, for validation, `fusion components` and the README.
runtime::ComponentSpec describe();

}  // namespace fusion::components::ahrs
