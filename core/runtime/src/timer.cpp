#include "fusion/runtime/timer.hpp"

#include <algorithm>
#include <chrono>
#include <limits>
#include <stdexcept>
#include <vector>

namespace fusion::runtime {

TimerService::TimerService(const Clock& clock) : clock_(clock) {
  if (clock_.isWallClock()) thread_ = std::thread([this] { run(); });
}

TimerService::~TimerService() {
  {
    std::lock_guard<std::mutex> lock(mutex_);
    stopping_ = true;
    for (auto& [id, t] : timers_)
      t.alive->store(false);
    timers_.clear();
  }
  wake_.notify_all();
  if (thread_.joinable()) thread_.join();
}

TimerService::Id TimerService::every(int64_t period_ns, Strand& strand,
                                     std::function<void()> callback) {
  if (period_ns <= 0) throw std::invalid_argument("timer period must be > 0 ns");
  std::lock_guard<std::mutex> lock(mutex_);
  const Id id = next_id_++;
  timers_[id] = Timer{period_ns, clock_.now_ns() + period_ns, &strand,
                      std::make_shared<std::function<void()>>(std::move(callback)),
                      std::make_shared<std::atomic<bool>>(true)};
  wake_.notify_all();
  return id;
}

void TimerService::cancel(Id id) {
  std::lock_guard<std::mutex> lock(mutex_);
  auto it = timers_.find(id);
  if (it == timers_.end()) return;
  it->second.alive->store(false);
  timers_.erase(it);
}

void TimerService::fireDue(std::unique_lock<std::mutex>& lock) {
  const int64_t now = clock_.now_ns();
  // Collect in due order, then post outside the lock (a post may run the task right here).
  std::multimap<int64_t, Timer> due;
  for (auto& [id, t] : timers_) {
    while (t.due_ns <= now) {
      due.emplace(t.due_ns, t);
      t.due_ns += t.period_ns;
      if (!clock_.isWallClock()) continue;  // sample clock: every tick fires, in order
      if (t.due_ns <= now) {                // wall clock: skip what a stall missed
        const int64_t missed = (now - t.due_ns) / t.period_ns + 1;
        skipped_ += missed;
        t.due_ns += missed * t.period_ns;
      }
    }
  }
  lock.unlock();
  std::vector<Strand*> posted;
  for (auto& [when, t] : due) {
    auto callback = t.callback;
    auto alive = t.alive;
    t.strand->post([callback, alive] {
      if (alive->load()) (*callback)();
    });
    if (std::find(posted.begin(), posted.end(), t.strand) == posted.end())
      posted.push_back(t.strand);
  }
  // A sample clock's poll() returns once the ticks ran on their strands: the caller
  // advances the clock next, and a tick must see the time it fired at.
  if (!clock_.isWallClock())
    for (Strand* s : posted)
      s->sync();
  lock.lock();
}

void TimerService::poll() {
  std::unique_lock<std::mutex> lock(mutex_);
  fireDue(lock);
}

void TimerService::run() {
  std::unique_lock<std::mutex> lock(mutex_);
  while (!stopping_) {
    fireDue(lock);
    if (stopping_) break;
    int64_t next = std::numeric_limits<int64_t>::max();
    for (const auto& [id, t] : timers_)
      next = std::min(next, t.due_ns);
    if (next == std::numeric_limits<int64_t>::max()) {
      wake_.wait(lock);
    } else {
      const int64_t wait_ns = next - clock_.now_ns();
      if (wait_ns > 0) wake_.wait_for(lock, std::chrono::nanoseconds(wait_ns));
    }
  }
}

}  // namespace fusion::runtime
