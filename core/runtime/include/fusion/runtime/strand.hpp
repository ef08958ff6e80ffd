#pragma once
// A strand runs the tasks posted to it one at a time, in order, never two at once: every
// callback of one component goes through its strand, so component code needs no locks.
//
// There is no thread of its own. The thread that posts to an idle strand runs the task at once
// (no hand-off latency on the DDS receive path) and then drains whatever was posted meanwhile;
// a post to a busy strand only enqueues. So a component that publishes from a callback, and
// whose sample comes straight back to it through intra-process delivery, is not re-entered: the
// nested post is queued and runs when the current task returns. Exceptions thrown by a task are
// caught, counted and reported through the error handler; they never escape into DDS threads.
//
// Backpressure. A strand's queue of samples is bounded (`limit`, 0 = unbounded): a sample
// dispatched to a strand whose queue is full makes the delivering thread (a driver's) wait for
// room, so the source slows down instead of memory growing. A DDS receive thread (samples from
// another process) cannot wait (flow.hpp): it queues a reliable sample over the limit (bounded
// by the reader's history; the remote writer's flow control is the backpressure there) and
// refuses a best-effort one (Overflow::kDrop: the caller counts it). A thread that is itself
// running a strand's task never waits (it is the one doing the work: waiting could close a cycle of
// strands, A's task feeding B while B's feeds A), so its dispatches are queued over the limit; they
// are bounded by what one task publishes. Neither does a thread wait for a held strand (nothing
// drains it before start). A thread inside a DDS call (a write delivering to readers of its
// process, a reader's listener) runs one task in place but drains the rest only once it is out of
// that call, and queues a sample for a full strand and waits once it is out of that call (flow.hpp:
// waiting inside, with DDS locks held, stalled a whole process's acknowledgments), so the queue can
// exceed its limit by what one DDS call delivers (at most the reader's history depth). Waiting is
// bounded: after `kMaxWaitMs` the sample is queued over the limit and counted, so a stall shows as
// a counted, logged overflow, never as a hang. Tasks posted with post() (events, timers: a few per
// second) are never refused.

#include <condition_variable>
#include <cstddef>
#include <deque>
#include <functional>
#include <mutex>

namespace fusion::runtime {

class Strand {
 public:
  using Task = std::function<void()>;
  using ErrorHandler = std::function<void(const char* what)>;
  enum class Overflow { kWait, kDrop };
  enum class Dispatched { kRan, kQueued, kDropped, kClosed };
  static constexpr int kMaxWaitMs = 5000;

  /// held: tasks queue up until release() (a node holds its components' strands until every
  /// component is configured, so no callback runs before start()).
  explicit Strand(ErrorHandler on_error = {}, bool held = false, std::size_t limit = 0)
      : running_(held), held_(held), limit_(limit), on_error_(std::move(on_error)) {}
  Strand(const Strand&) = delete;
  Strand& operator=(const Strand&) = delete;

  /// Runs or enqueues the task, whatever the queue's length. Returns false (and drops the task)
  /// once close() was called.
  bool post(Task task);
  /// A sample's task: an idle strand runs `f` in place without wrapping it in a Task (no
  /// allocation on the hot path); a busy one queues it, or, when the queue is full, waits for
  /// room, or refuses it when `overflow` is kDrop and the caller is a DDS receive thread (a
  /// sample from another process, which that thread cannot wait for; see the file comment).
  template <class F>
  Dispatched dispatch(F&& f, Overflow overflow = Overflow::kWait) {
    std::unique_lock<std::mutex> lock(mutex_);
    if (closed_) return Dispatched::kClosed;
    if (running_ || !queue_.empty()) {
      if (full(lock)) {
        if (overflow == Overflow::kDrop && onReceiveThread()) {
          ++dropped_;
          return Dispatched::kDropped;
        }
        if (insideDds()) {  // queued now; the wait once this thread is out of DDS (flow.hpp)
          enqueue(Task(std::forward<F>(f)));
          awaitRoomLater();
          return Dispatched::kQueued;
        }
        if (!waitForRoom(lock)) return Dispatched::kClosed;
      }
      if (running_ || !queue_.empty()) {  // still busy after a wait (the usual case)
        enqueue(Task(std::forward<F>(f)));
        return Dispatched::kQueued;
      }
    }
    running_ = true;
    lock.unlock();
    ++tls_running_;
    runGuarded(f);
    --tls_running_;
    lock.lock();
    finishOrDefer(lock);
    return Dispatched::kRan;
  }
  /// Starts running the tasks queued while held (on the calling thread).
  void release();
  /// Refuses new tasks, drops queued ones and waits until a running task has returned.
  /// Must not be called from inside a task of this strand.
  void close();
  /// Tasks that threw.
  long failures() const;
  /// Waits (up to kMaxWaitMs) until a full queue has room again; at once if it has. What a
  /// dispatch inside a DDS call owes, done when the thread is out of it (flow.hpp).
  void awaitRoom();
  /// Runs the tasks queued behind the one a thread ran inside a DDS call, once that thread is
  /// out of it (flow.hpp); the strand stayed "running" for it meanwhile.
  void drainDeferred();

  struct Stats {
    std::size_t limit = 0;  // the bound (0: unbounded)
    std::size_t peak = 0;   // the longest the queue has been
    long waits = 0;         // dispatches that waited for room (backpressure)
    long dropped = 0;       // dispatches refused (Overflow::kDrop)
    long over_limit = 0;    // queued over the bound after kMaxWaitMs of waiting
    double waited_s = 0.0;  // total time dispatches waited
  };
  Stats stats() const;

 private:
  void drain(std::unique_lock<std::mutex>& lock);
  // After a task run in place: drains the queue, or, inside a DDS call, leaves it to the thread's
  // return from that call (a drain there could run other threads' tasks for long with the DDS
  // writer's lock held, stalling every acknowledgment its process receives).
  void finishOrDefer(std::unique_lock<std::mutex>& lock);
  void enqueue(Task t);
  bool full(std::unique_lock<std::mutex>& lock) const;  // a dispatch from this thread must wait
  static bool insideDds();
  static bool onReceiveThread();
  void awaitRoomLater();
  void awaitDrainLater();
  bool waitForRoom(std::unique_lock<std::mutex>& lock);  // false: closed meanwhile
  template <class F>
  void runGuarded(F& f) {
    try {
      f();
    } catch (const std::exception& e) {
      fail(e.what());
    } catch (...) {
      fail("unknown exception");
    }
  }
  void fail(const char* what);
  // How many strands' tasks the calling thread is running (nested through in-process delivery).
  static thread_local int tls_running_;
  mutable std::mutex mutex_;
  std::condition_variable idle_, room_;
  std::deque<Task> queue_;
  bool running_;
  bool held_;  // held and not released yet: running_ stands for the hold, no thread runs
  bool closed_ = false;
  std::size_t limit_;
  int waiting_ = 0;  // dispatches waiting for room
  long failures_ = 0;
  std::size_t peak_ = 0;
  long waits_ = 0, dropped_ = 0, over_limit_ = 0;
  double waited_s_ = 0.0;
  ErrorHandler on_error_;
};

}  // namespace fusion::runtime
