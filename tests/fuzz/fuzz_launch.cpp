// libFuzzer harness: the launch-file loader (`fusion check`), every component type registered.
// Any input must end in a LaunchError (every problem located) or a valid configuration: another
// exception, a crash, a sanitizer report or a run past libFuzzer's -timeout is a finding.
#include <cstddef>
#include <cstdint>
#include <string>

#include "fusion/runtime/launch.hpp"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string yaml(reinterpret_cast<const char*>(data), size);
  try {
    // Named as a file beside the test launch files, so that their relative scenario paths resolve.
    const auto cfg = fusion::runtime::loadLaunchString(yaml, FUSION_FUZZ_LAUNCH_NAME);
    (void)cfg.describe();  // what `fusion check` prints of a valid file
  } catch (const fusion::runtime::LaunchError& e) {
    for (const auto& issue : e.issues())
      (void)issue.str();
  }
  return 0;
}
