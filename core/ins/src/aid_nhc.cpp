// The local filter's non-holonomic constraint (a ground vehicle): no sideways or vertical body
// velocity, on its own grid.
#include "fusion/ins/local_filter.hpp"
#include "local_filter_text.hpp"

namespace fusion::ins {

using namespace local_filter_text;  // NOLINT: the filter's message helpers

void LocalFilter::onNhc(int64_t t) {
  recordBegin(t);
  report(t, Aid::kNhc,
         ekf_.updateNonHolonomic(config_.nhc_sigma_mps, config_.nhc_vertical_sigma_mps));
  recordEnd(t, false);
  next_nhc_ += config_.nhc_period_ns;
}

}  // namespace fusion::ins
