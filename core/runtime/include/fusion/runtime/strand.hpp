#pragma once
// A strand runs the tasks posted to it one at a time, in order, never two at once: every
// callback of one component goes through its strand, so component code needs no locks.
// Exceptions thrown by a task are caught, counted and reported through the error handler; they
// never escape into the thread that runs them.
//
// Two ways to run:
// - Inline (the default, for tests and tools): no thread of its own. The thread that posts to an
//   idle strand runs the task at once and then drains whatever was posted meanwhile; a post to a
//   busy strand only enqueues, so a nested post is queued, never re-entered.
// - Worker (StrandOptions::worker, what a node gives each component): a thread of its own runs
//   every task. A post only enqueues, so no component code ever runs on a Fast DDS thread (a
//   listener, or inside another component's write() for in-process delivery). That is the
//   runtime's one rule against the stalls of lossless replay across processes: a thread that
//   waits for acknowledgments or for room is never one that DDS needs to take them in.
//
// Backpressure (worker strands with a queue_limit). A post never blocks: a DDS thread may be
// posting. Instead, a thread inside a BackpressureScope (Publisher::publish wraps its write in
// one) that posted to a full strand waits, when it leaves the scope, until the strand has worked
// its queue down to half the limit. So a replay driver, or a component that publishes faster
// than its in-process subscribers can follow, is held back instead of growing their queues
// without bound. It does not wait for its own strand, nor for a strand whose thread is itself
// waiting for room (a cycle: the master's reset command to a local whose nav fills the master),
// nor for a strand that makes no progress for 10 s (counted, see stalls(), and warned).

#include <atomic>
#include <condition_variable>
#include <cstddef>
#include <cstdint>
#include <deque>
#include <functional>
#include <mutex>
#include <string>
#include <thread>

namespace fusion::runtime {

struct StrandOptions {
  /// Tasks queue up until release() (a node holds its components' strands until every
  /// component is configured, so no callback runs before start()).
  bool held = false;
  /// Run the tasks on a thread of the strand's own (see the file comment).
  bool worker = false;
  /// Worker strands: the queue length at which posters in a BackpressureScope wait (0: never).
  std::size_t queue_limit = 0;
  /// For the messages of a stalled queue (the component's instance name).
  std::string name;
};

class Strand {
 public:
  using Task = std::function<void()>;
  using ErrorHandler = std::function<void(const char* what)>;

  explicit Strand(ErrorHandler on_error = {}, bool held = false)
      : Strand(std::move(on_error), StrandOptions{held, false, 0, {}}) {}
  Strand(ErrorHandler on_error, StrandOptions options);
  ~Strand();
  Strand(const Strand&) = delete;
  Strand& operator=(const Strand&) = delete;

  /// Runs or enqueues the task. Returns false (and drops the task) once close() was called.
  bool post(Task task);
  /// The same, but an idle inline strand runs `f` in place without wrapping it in a Task (no
  /// allocation on the hot path); a busy one, or a worker strand, queues it.
  template <class F>
  bool dispatch(F&& f) {
    if (worker_) return post(Task(std::forward<F>(f)));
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
  /// Starts running the tasks queued while held (inline: on the calling thread).
  void release();
  /// Refuses new tasks, drops queued ones and waits until a running task has returned (a worker
  /// strand joins its thread). Must not be called from inside a task of this strand.
  void close();
  /// Worker strands: returns once every task posted before the call has run (or the strand was
  /// closed). Inline strands have run them already. Not from a task of this strand.
  void sync();
  /// May a reader take another sample for this strand now (ReaderFlow::admit)? Always inside a
  /// BackpressureScope (in-process delivery within a publisher's write: the publisher waits for
  /// room afterwards instead); elsewhere (a DDS receive thread), only while the queue is below
  /// the limit.
  bool admit();
  /// Tasks queued or running (a worker strand that still has work).
  bool busy() const;
  /// Tasks that threw.
  long failures() const;
  /// Backpressure waits given up because the strand made no progress for 10 s.
  long stalls() const { return stalls_.load(); }

 private:
  friend class BackpressureScope;
  void drain(std::unique_lock<std::mutex>& lock);
  void work();
  void waitForRoom();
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
  std::condition_variable idle_;      // inline: the running task returned
  std::condition_variable wake_;      // worker: a task was posted, released or closed
  std::condition_variable progress_;  // worker: a task ran (waiters for room or sync)
  std::deque<Task> queue_;
  bool running_;
  bool held_;  // held and not released yet: running_ stands for the hold, no thread runs
  bool closed_ = false;
  long failures_ = 0;
  ErrorHandler on_error_;
  const bool worker_;
  const std::size_t limit_;
  const std::string name_;
  bool sleeping_ = false;  // the worker waits on wake_
  int waiters_ = 0;        // threads waiting on progress_
  uint64_t posted_ = 0, done_ = 0;
  std::atomic<bool> closing_{false};
  std::atomic<bool> waiting_for_room_{false};  // the worker waits for room in another strand
  std::atomic<long> stalls_{0};
  std::thread thread_;
};

/// See the file comment of strand.hpp. Nested scopes wait once, when the outermost one ends.
class BackpressureScope {
 public:
  BackpressureScope();
  ~BackpressureScope();
  BackpressureScope(const BackpressureScope&) = delete;
  BackpressureScope& operator=(const BackpressureScope&) = delete;
};

}  // namespace fusion::runtime
