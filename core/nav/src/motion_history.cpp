#include "fusion/nav/motion_history.hpp"

#include <algorithm>

namespace fusion::nav {

void MotionHistory::add(int64_t t_ns, const Vec3& dv_n) {
  if (h_.empty()) {
    h_.push_back({t_ns, dv_n});
    return;
  }
  if (t_ns <= h_.back().t_ns) {
    h_.back().sum += dv_n;
    return;
  }
  h_.push_back({t_ns, h_.back().sum + dv_n});
  // keep one entry at or before t - window, so that the whole window interpolates
  while (h_.size() > 2 && h_[1].t_ns <= t_ns - window_ns_)
    h_.pop_front();
}

std::optional<Vec3> MotionHistory::at(int64_t t_ns) const {
  if (h_.empty() || t_ns < h_.front().t_ns || t_ns > h_.back().t_ns) return std::nullopt;
  const auto b = std::lower_bound(h_.begin(), h_.end(), t_ns,
                                  [](const Entry& e, int64_t t) { return e.t_ns < t; });
  if (b->t_ns == t_ns || b == h_.begin()) return b->sum;
  const auto a = b - 1;
  const double w = static_cast<double>(t_ns - a->t_ns) / static_cast<double>(b->t_ns - a->t_ns);
  return Vec3(a->sum + w * (b->sum - a->sum));
}

std::optional<Vec3> MotionHistory::velocityChange(int64_t from_ns, int64_t to_ns) const {
  if (from_ns > to_ns) return std::nullopt;
  const auto a = at(from_ns), b = at(to_ns);
  if (!a || !b) return std::nullopt;
  return Vec3(*b - *a);
}

}  // namespace fusion::nav
