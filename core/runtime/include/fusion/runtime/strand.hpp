#pragma once
// A strand runs the tasks posted to it one at a time, in order, never two at once: every
// callback of one component goes through its strand, so component code needs no locks.
// Exceptions thrown by a task are caught, counted and reported through the error handler; they
// never escape into the thread that runs them.
//
// An Executor's threads run the tasks. A node has one executor for all its components' strands
// (its `threads`, launch.hpp); a strand given none gets a thread of its own. A post only enqueues,
// so no component code ever runs on a Fast DDS thread (a listener, or inside another component's
// write() for in-process delivery), nor re-enters a task that posts to its own strand. That is the
// runtime's one rule against the stalls of lossless replay across processes: a thread that waits
// for acknowledgments or for room is never one that DDS needs to take them in. Samples that one
// component of a node publishes to another are run by the same thread, without a hand-off.
// (Until 2026-12-22 a strand could also run inline, on the posting thread; only unit tests used
// it, so there is one way now.)
//
// Backpressure (strands with a queue_limit). A post never blocks: a DDS thread may be
// posting. Instead, a thread inside a BackpressureScope (Publisher::publish wraps its write in
// one) that posted to a full strand waits, when it leaves the scope, until the strand has worked
// its queue down to half the limit. So a replay driver, or a component that publishes faster
// than the components of another node in this process can follow, is held back instead of
// growing their queues without bound. It does not wait for a strand of its own executor (that
// thread is the one that would have to run it), nor for one whose executor's thread is itself
// waiting for room (a cycle), nor for a strand that makes no progress for 10 s (counted, see
// stalls(), and warned).

#include <atomic>
#include <condition_variable>
#include <cstddef>
#include <cstdint>
#include <deque>
#include <functional>
#include <memory>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

#include "fusion/runtime/task.hpp"

namespace fusion::runtime {

class Strand;

/// Threads that run the tasks of many strands, a few at a time each, in turn; a strand on one
/// thread at a time. Another thread is woken only when more strands are ready than awake threads
/// are free to take them (a backlog): a node that keeps up with its data runs mostly on one
/// thread, and a replay as fast as the pipeline goes uses the cores it has.
class Executor {
 public:
  explicit Executor(std::string name = "executor", int threads = 1);
  /// Joins the threads. Close every strand it runs first.
  ~Executor();
  Executor(const Executor&) = delete;
  Executor& operator=(const Executor&) = delete;
  int threads() const { return static_cast<int>(threads_.size()); }

 private:
  friend class Strand;
  void schedule(Strand* s);
  void unschedule(Strand* s);  // removes it, and waits while it runs
  void run();
  // Under mutex_: more strands ready than awake threads free to take them (a thread inside a
  // batch may stay there long: a long task must not hold a ready strand back).
  bool backlog() const {
    return sleeping_ > 0 &&
           static_cast<int>(ready_.size()) > awake_ - static_cast<int>(running_.size());
  }
  std::mutex mutex_;
  std::condition_variable wake_, idle_;
  std::deque<Strand*> ready_;
  std::vector<Strand*> running_;  // the strands its threads run now
  int awake_ = 0, sleeping_ = 0;  // its threads: taking or running a batch / waiting for work
  bool stopping_ = false;
  std::atomic<int> waiting_for_room_{0};  // its threads that wait for room in another strand
  std::string name_;
  std::vector<std::thread> threads_;
};

struct StrandOptions {
  /// Tasks queue up until release() (a node holds its components' strands until every
  /// component is configured, so no callback runs before start()).
  bool held = false;
  /// The queue length at which posters in a BackpressureScope wait (0: never).
  std::size_t queue_limit = 0;
  /// For the messages of a stalled queue (the component's instance name).
  std::string name;
  /// The executor to run on; none: a thread of the strand's own.
  Executor* executor = nullptr;
};

class Strand {
 public:
  using Task = runtime::Task;  // task.hpp: move-only, small callables without an allocation
  using ErrorHandler = std::function<void(const char* what)>;

  /// A strand on a thread of its own.
  explicit Strand(ErrorHandler on_error = {}, bool held = false)
      : Strand(std::move(on_error), StrandOptions{held, 0, {}, nullptr}) {}
  Strand(ErrorHandler on_error, StrandOptions options);
  ~Strand();
  Strand(const Strand&) = delete;
  Strand& operator=(const Strand&) = delete;

  /// Enqueues the task. Returns false (and drops the task) once close() was called.
  bool post(Task task);
  /// Starts running the tasks queued while held.
  void release();
  /// Refuses new tasks, drops queued ones and waits until a running task has returned. Must not
  /// be called from inside a task of this strand.
  void close();
  /// Returns once every task posted before the call has run (or the strand was closed or is
  /// held). From a task of this strand's executor it returns at once (it cannot wait there).
  void sync();
  /// May a reader take another sample for this strand now (ReaderFlow::admit)? Always inside a
  /// BackpressureScope (in-process delivery within a publisher's write: the publisher waits for
  /// room afterwards instead, when it can); elsewhere (a DDS receive thread, or the strand's own
  /// resume task), only while the queue is below the limit.
  bool admit();
  /// Tasks queued or running (the strand still has work).
  bool busy() const;
  /// Tasks queued behind the one running (0 outside a task: the whole queue).
  std::size_t queued() const;
  /// Tasks that threw.
  long failures() const;
  /// Backpressure waits given up because the strand made no progress for 10 s.
  long stalls() const { return stalls_.load(); }
  /// CPU time its tasks used so far, s (thread time, measured per batch by the executor).
  double cpuSeconds() const { return static_cast<double>(cpu_ns_.load()) * 1e-9; }

 private:
  friend class Executor;
  friend class BackpressureScope;
  bool runBatch();  // on the executor: a few tasks; true when more are queued (still scheduled)
  void waitForRoom();
  void noteFull();  // the calling thread, in a scope, found this strand full
  void runGuarded(Task& f) {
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
  std::condition_variable idle_;      // the running task returned
  std::condition_variable progress_;  // a task ran (waiters for room or sync)
  std::deque<Task> queue_;
  std::vector<Task> batch_;               // the batch being run (runBatch), unlocked
  std::atomic<std::size_t> in_batch_{0};  // of it, the tasks behind the one running
  // Tasks queued or in the batch, not yet run: what the queue limit bounds. Under mutex_.
  std::size_t pending() const { return queue_.size() + in_batch_.load(std::memory_order_relaxed); }
  bool running_ = false;
  bool held_;  // held and not released yet
  bool closed_ = false;
  long failures_ = 0;
  ErrorHandler on_error_;
  std::unique_ptr<Executor> own_executor_;
  Executor* executor_ = nullptr;  // own_executor_'s or the one given
  const std::size_t limit_;
  const std::string name_;
  bool scheduled_ = false;            // in the executor's ready list, or running there
  int waiters_ = 0;                   // threads in sync(), waiting on progress_
  std::atomic<int> room_waiters_{0};  // threads in waitForRoom() (changed under mutex_)
  uint64_t posted_ = 0, done_ = 0;
  std::atomic<bool> closing_{false};
  std::atomic<long> stalls_{0};
  std::atomic<int64_t> cpu_ns_{0};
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
