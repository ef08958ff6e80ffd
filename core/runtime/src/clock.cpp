#include "fusion/runtime/clock.hpp"

#include <chrono>

namespace fusion::runtime {

int64_t WallClock::now_ns() const {
  return std::chrono::duration_cast<std::chrono::nanoseconds>(
             std::chrono::system_clock::now().time_since_epoch())
      .count();
}

void ManualClock::advanceTo(int64_t t_ns) {
  int64_t cur = now_.load();
  while (t_ns > cur && !now_.compare_exchange_weak(cur, t_ns)) {
  }
}

}  // namespace fusion::runtime
