#pragma once
// The runtime clock: the wall clock live, a manually advanced sample clock in replay and tests.
// Core code never reads a clock; components get time from here (and stamps from their data).

#include <atomic>
#include <cstdint>

namespace fusion::runtime {

class Clock {
 public:
  virtual ~Clock() = default;
  /// Nanoseconds on the vehicle's common time base.
  virtual int64_t now_ns() const = 0;
  /// True for the wall clock (timers wait in real time); false for a sample clock.
  virtual bool isWallClock() const = 0;
};

/// CLOCK_REALTIME in nanoseconds since the Unix epoch (the vehicle time base live).
class WallClock final : public Clock {
 public:
  int64_t now_ns() const override;
  bool isWallClock() const override { return true; }
};

/// Time that moves only when told to: by a replay driver (sample time) or a test.
class ManualClock final : public Clock {
 public:
  explicit ManualClock(int64_t start_ns = 0) : now_(start_ns) {}
  int64_t now_ns() const override { return now_.load(); }
  bool isWallClock() const override { return false; }
  /// Moves time forward (never backwards: an earlier value is ignored).
  void advanceTo(int64_t t_ns);

 private:
  std::atomic<int64_t> now_;
};

}  // namespace fusion::runtime
