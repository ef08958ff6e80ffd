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

#include <condition_variable>
#include <deque>
#include <functional>
#include <mutex>

namespace fusion::runtime {

class Strand {
 public:
  using Task = std::function<void()>;
  using ErrorHandler = std::function<void(const char* what)>;

  /// held: tasks queue up until release() (a node holds its components' strands until every
  /// component is configured, so no callback runs before start()).
  explicit Strand(ErrorHandler on_error = {}, bool held = false)
      : running_(held), held_(held), on_error_(std::move(on_error)) {}
  Strand(const Strand&) = delete;
  Strand& operator=(const Strand&) = delete;

  /// Runs or enqueues the task. Returns false (and drops the task) once close() was called.
  bool post(Task task);
  /// The same, but an idle strand runs `f` in place without wrapping it in a Task (no
  /// allocation on the hot path); a busy one queues it.
  template <class F>
  bool dispatch(F&& f) {
    std::unique_lock<std::mutex> lock(mutex_);
    if (closed_) return false;
    if (running_ || !queue_.empty()) {
      queue_.emplace_back(std::forward<F>(f));
      return true;
    }
    running_ = true;
    lock.unlock();
    runGuarded(f);
    lock.lock();
    drain(lock);
    return true;
  }
  /// Starts running the tasks queued while held (on the calling thread).
  void release();
  /// Refuses new tasks, drops queued ones and waits until a running task has returned.
  /// Must not be called from inside a task of this strand.
  void close();
  /// Tasks that threw.
  long failures() const;

 private:
  void drain(std::unique_lock<std::mutex>& lock);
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
  mutable std::mutex mutex_;
  std::condition_variable idle_;
  std::deque<Task> queue_;
  bool running_;
  bool held_;  // held and not released yet: running_ stands for the hold, no thread runs
  bool closed_ = false;
  long failures_ = 0;
  ErrorHandler on_error_;
};

}  // namespace fusion::runtime
