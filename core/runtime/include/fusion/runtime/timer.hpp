#pragma once
// Periodic timers on the runtime clock. A due timer posts its callback to the owner's strand,
// so a timer never runs concurrently with the component's other callbacks.
// - Wall clock: one thread per process waits for the next due time.
// - Sample clock (ManualClock): nothing runs by itself; the replay driver or a test calls poll()
//   after advancing the clock, and every timer due by then fires, in due order. So a replay at
//   any speed fires the same timers at the same sample times.
// Fixed-rate: the next due time is the previous one plus the period; a timer that fell more
// than one period behind (a stalled process) skips the missed ticks and counts them.

#include <atomic>
#include <condition_variable>
#include <cstdint>
#include <functional>
#include <map>
#include <memory>
#include <mutex>
#include <thread>

#include "fusion/runtime/clock.hpp"
#include "fusion/runtime/strand.hpp"

namespace fusion::runtime {

class TimerService {
 public:
  using Id = uint64_t;
  explicit TimerService(const Clock& clock);
  ~TimerService();
  TimerService(const TimerService&) = delete;
  TimerService& operator=(const TimerService&) = delete;

  /// Every period_ns from now (first tick one period from now). period_ns must be > 0.
  Id every(int64_t period_ns, Strand& strand, std::function<void()> callback);
  void cancel(Id id);
  /// Fires every timer that is due at clock.now_ns(); for sample clocks.
  void poll();
  /// Ticks skipped because the process fell behind, over all timers.
  long skipped() const { return skipped_.load(); }

 private:
  struct Timer {
    int64_t period_ns;
    int64_t due_ns;
    Strand* strand;
    std::shared_ptr<std::function<void()>> callback;
    std::shared_ptr<std::atomic<bool>> alive;
  };
  void run();
  void fireDue(std::unique_lock<std::mutex>& lock);

  const Clock& clock_;
  std::mutex mutex_;
  std::condition_variable wake_;
  std::map<Id, Timer> timers_;
  Id next_id_ = 1;
  bool stopping_ = false;
  std::atomic<long> skipped_{0};
  std::thread thread_;
};

}  // namespace fusion::runtime
