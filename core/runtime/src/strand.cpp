#include "fusion/runtime/strand.hpp"

#include <time.h>

#include <algorithm>
#include <chrono>
#include <vector>

#include "fusion/runtime/log.hpp"

namespace fusion::runtime {

namespace {

thread_local Executor* tl_executor = nullptr;  // the executor whose thread this is
thread_local Strand* tl_running = nullptr;     // the strand whose task this thread runs
thread_local int tl_scope_depth = 0;           // BackpressureScope nesting on this thread
thread_local std::vector<Strand*> tl_full;     // strands this thread found full in its scope

constexpr auto kStallLimit = std::chrono::seconds(10);
// Tasks an executor runs of one strand before it turns to the next ready one: enough to keep
// the thread on one component's code a while, few enough that a latency-critical component
// (nav_now) beside a busy one waits at most a few tasks.
constexpr std::size_t kBatch = 16;

int64_t threadCpuNs() {
  timespec ts{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return static_cast<int64_t>(ts.tv_sec) * 1'000'000'000 + ts.tv_nsec;
}

}  // namespace

// ---- Executor ----

Executor::Executor(std::string name, int threads) : name_(std::move(name)) {
  const int n = std::max(1, threads);
  std::lock_guard<std::mutex> lock(mutex_);
  awake_ = n;  // each counts itself out when it first waits
  for (int i = 0; i < n; ++i)
    threads_.emplace_back([this] { run(); });
}

Executor::~Executor() {
  {
    std::lock_guard<std::mutex> lock(mutex_);
    stopping_ = true;
    ready_.clear();
  }
  wake_.notify_all();
  for (auto& t : threads_)
    if (t.joinable()) t.join();
}

void Executor::schedule(Strand* s) {
  bool wake;
  {
    std::lock_guard<std::mutex> lock(mutex_);
    if (stopping_) return;
    ready_.push_back(s);
    wake = awake_ == 0 || backlog();
  }
  if (wake) wake_.notify_one();
}

void Executor::unschedule(Strand* s) {
  std::unique_lock<std::mutex> lock(mutex_);
  ready_.erase(std::remove(ready_.begin(), ready_.end(), s), ready_.end());
  if (tl_executor == this && tl_running == s) return;  // from its own task: it is running
  idle_.wait(lock,
             [&] { return std::find(running_.begin(), running_.end(), s) == running_.end(); });
}

void Executor::run() {
  tl_executor = this;
  // CPU time per strand: one read of the thread's clock per batch, the time since the previous
  // read going to the batch that just ran (a sleeping thread uses none, so only the executor's
  // few instructions between batches are added to it).
  int64_t cpu_last = threadCpuNs();
  std::unique_lock<std::mutex> lock(mutex_);
  for (;;) {
    while (!stopping_ && ready_.empty()) {
      --awake_;
      ++sleeping_;
      wake_.wait(lock);
      --sleeping_;
      ++awake_;
    }
    if (stopping_) break;
    Strand* s = ready_.front();
    ready_.pop_front();
    running_.push_back(s);
    if (backlog()) wake_.notify_one();  // more ready than the others awake will take
    lock.unlock();
    const bool more = s->runBatch();
    const int64_t cpu = threadCpuNs();
    s->cpu_ns_.fetch_add(cpu - cpu_last, std::memory_order_relaxed);
    cpu_last = cpu;
    lock.lock();
    running_.erase(std::find(running_.begin(), running_.end(), s));
    if (more) ready_.push_back(s);
    idle_.notify_all();
  }
  --awake_;
}

// ---- Strand ----

Strand::Strand(ErrorHandler on_error, StrandOptions options)
    : held_(options.held),
      on_error_(std::move(on_error)),
      limit_(options.queue_limit),
      name_(std::move(options.name)) {
  executor_ = options.executor;
  if (!executor_) {
    own_executor_ = std::make_unique<Executor>(name_);
    executor_ = own_executor_.get();
  }
}

Strand::~Strand() {
  close();
  own_executor_.reset();  // joins its thread while the rest of the strand still exists
}

void Strand::noteFull() {
  if (tl_scope_depth == 0 || tl_executor == executor_) return;
  if (std::find(tl_full.begin(), tl_full.end(), this) == tl_full.end()) tl_full.push_back(this);
}

bool Strand::post(Task task) {
  std::unique_lock<std::mutex> lock(mutex_);
  if (closed_) return false;
  queue_.push_back(std::move(task));
  ++posted_;
  const bool schedule = !held_ && !scheduled_;
  if (schedule) scheduled_ = true;
  if (limit_ > 0 && pending() >= limit_) noteFull();
  lock.unlock();
  if (schedule) executor_->schedule(this);
  return true;
}

void Strand::fail(const char* what) {
  if (on_error_) on_error_(what);
  std::lock_guard<std::mutex> lock(mutex_);
  ++failures_;
}

bool Strand::runBatch() {
  // A batch is taken from the queue at once (one lock, not one per task: the lock is what a
  // poster on another thread contends for) and run unlocked; close() drops what is left of it.
  std::unique_lock<std::mutex> lock(mutex_);
  running_ = true;
  Strand* outer = tl_running;
  tl_running = this;
  if (!queue_.empty() && !closed_ && !held_) {
    const std::size_t k = std::min(kBatch, queue_.size());
    batch_.clear();
    for (std::size_t i = 0; i < k; ++i) {
      batch_.push_back(std::move(queue_.front()));
      queue_.pop_front();
    }
    in_batch_.store(k, std::memory_order_relaxed);  // still the queue's: pending() counts them
    lock.unlock();
    std::size_t ran = 0;
    for (auto& t : batch_) {
      if (closing_.load(std::memory_order_relaxed)) break;
      in_batch_.store(k - ran - 1, std::memory_order_relaxed);
      runGuarded(t);
      t = nullptr;  // what the task holds (a sample) goes now, not with the next one
      ++ran;
      // A publisher waiting for room is woken once, when there is room (not after every task:
      // a futex wake per task was a tenth of a fast replay's CPU).
      if (room_waiters_.load(std::memory_order_relaxed) > 0) {
        std::lock_guard<std::mutex> l(mutex_);
        if (room_waiters_ > 0 && pending() <= limit_ / 2) progress_.notify_all();
      }
    }
    batch_.clear();
    in_batch_.store(0, std::memory_order_relaxed);
    lock.lock();
    done_ += ran;
  }
  tl_running = outer;
  running_ = false;
  const bool more = !queue_.empty() && !closed_ && !held_;
  scheduled_ = more;
  idle_.notify_all();
  if (waiters_ > 0 || (room_waiters_ > 0 && pending() <= limit_ / 2)) progress_.notify_all();
  return more;
}

void Strand::release() {
  std::unique_lock<std::mutex> lock(mutex_);
  held_ = false;
  const bool schedule = !scheduled_ && !queue_.empty() && !closed_;
  if (schedule) scheduled_ = true;
  lock.unlock();
  if (schedule) executor_->schedule(this);
  progress_.notify_all();
}

void Strand::close() {
  std::unique_lock<std::mutex> lock(mutex_);
  closing_ = true;
  closed_ = true;
  queue_.clear();
  progress_.notify_all();
  lock.unlock();
  executor_->unschedule(this);  // and waits while a task of it runs
  lock.lock();
  if (tl_running != this) idle_.wait(lock, [this] { return !running_; });
}

void Strand::sync() {
  if (tl_executor == executor_) return;
  std::unique_lock<std::mutex> lock(mutex_);
  const uint64_t target = posted_;
  ++waiters_;
  progress_.wait(lock, [&] { return closed_ || held_ || done_ >= target; });
  --waiters_;
}

bool Strand::admit() {
  if (limit_ == 0) return true;
  std::lock_guard<std::mutex> lock(mutex_);
  if (pending() < limit_ || closed_) return true;
  if (tl_scope_depth == 0) return false;  // a receive thread, or the resume task: pause
  noteFull();
  return true;
}

bool Strand::busy() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return running_ || (!queue_.empty() && !held_);
}

std::size_t Strand::queued() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return pending();
}

long Strand::failures() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return failures_;
}

// Until the queue is down to half the limit, so that a held-back producer then runs a while
// instead of waking for every task.
void Strand::waitForRoom() {
  Executor* mine = tl_executor;
  Strand* self = tl_running;
  std::unique_lock<std::mutex> lock(mutex_);
  if (closed_ || held_ || pending() < limit_) return;
  ++room_waiters_;
  if (mine) ++mine->waiting_for_room_;
  uint64_t seen = done_;
  auto last_progress = std::chrono::steady_clock::now();
  while (!closed_ && pending() > limit_ / 2) {
    if (executor_->waiting_for_room_.load() > 0) break;  // its thread waits for room: a cycle
    if (self && self->closing_.load()) break;            // our own component is stopping
    progress_.wait_for(lock, std::chrono::milliseconds(20));
    const auto now = std::chrono::steady_clock::now();
    if (done_ != seen) {
      seen = done_;
      last_progress = now;
    } else if (now - last_progress >= kStallLimit) {
      ++stalls_;
      Logger("runtime").warn(
          "the input queue of '", name_, "' (", pending(),
          " tasks) has not moved for 10 s: its publisher stops waiting for room and goes on "
          "(the queue may now grow; is that component stuck in a callback?)");
      break;
    }
  }
  --room_waiters_;
  if (mine) --mine->waiting_for_room_;
}

BackpressureScope::BackpressureScope() {
  ++tl_scope_depth;
}

BackpressureScope::~BackpressureScope() {
  if (--tl_scope_depth > 0 || tl_full.empty()) return;
  std::vector<Strand*> full;
  full.swap(tl_full);
  for (Strand* s : full)
    s->waitForRoom();
}

}  // namespace fusion::runtime
