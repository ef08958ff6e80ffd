#pragma once
// NavState <-> INS state and covariance, shared by the components that read or write NavState
// (filters, nav_now): the library fusion_component_common.
#include <time.h>

#include "fusion/nav/federated.hpp"
#include "fusion/runtime/wire_types.hpp"

namespace fusion::components {

void fillNavState(msg::NavState& m, int64_t t_ns, const std::string& id, uint32_t resets,
                  const nav::InsState& s, const nav::Vec3& bg, const nav::Vec3& ba,
                  const nav::InsEkf::Cov& P, uint32_t recentred = 0);

/// A "no estimate at t_ns" marker (status 1): a filter that is not aligned yet still publishes on
/// its grid, so that the master knows from the stream alone that no estimate comes for t_ns.
void fillNoEstimate(msg::NavState& m, int64_t t_ns, const std::string& id);

using nav::NavEstimate;
/// False when the message is not a 15-state estimate with a finite covariance (a marker,
/// status 1, is not an estimate: check status first).
bool readNavState(const msg::NavState& m, NavEstimate* out);

/// CPU time of the calling thread, s (the filters report their callbacks' share in health).
inline double threadCpuSeconds() {
  timespec ts{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return static_cast<double>(ts.tv_sec) + static_cast<double>(ts.tv_nsec) * 1e-9;
}

}  // namespace fusion::components
