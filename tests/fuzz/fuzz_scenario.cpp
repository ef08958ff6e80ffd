// libFuzzer harness: the scenario loader (a `sim` source's `scenario:` file). Any input must end
// in a LaunchError or a scenario; anything else is a finding.
#include <cstddef>
#include <cstdint>
#include <string>

#include "fusion/runtime/launch.hpp"
#include "fusion/scenario/scenario.hpp"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string yaml(reinterpret_cast<const char*>(data), size);
  try {
    (void)fusion::scenario::loadScenarioString(yaml, "fuzz_scenario.yaml");
  } catch (const fusion::runtime::LaunchError& e) {
    for (const auto& issue : e.issues())
      (void)issue.str();
  }
  return 0;
}
