#include "fusion/runtime/strand.hpp"

#include <algorithm>
#include <chrono>
#include <vector>

#include "fusion/runtime/log.hpp"

namespace fusion::runtime {

namespace {

thread_local Strand* tl_worker_of = nullptr;  // the strand whose worker thread this is
thread_local int tl_scope_depth = 0;          // BackpressureScope nesting on this thread
thread_local std::vector<Strand*> tl_full;    // strands this thread found full in its scope

constexpr auto kStallLimit = std::chrono::seconds(10);

}  // namespace

Strand::Strand(ErrorHandler on_error, StrandOptions options)
    : running_(options.held && !options.worker),
      held_(options.held),
      on_error_(std::move(on_error)),
      worker_(options.worker),
      limit_(options.worker ? options.queue_limit : 0),
      name_(std::move(options.name)) {
  if (worker_) thread_ = std::thread([this] { work(); });
}

Strand::~Strand() {
  close();
}

bool Strand::post(Task task) {
  std::unique_lock<std::mutex> lock(mutex_);
  if (closed_) return false;
  queue_.push_back(std::move(task));
  ++posted_;
  if (worker_) {
    if (sleeping_) wake_.notify_one();
    if (limit_ > 0 && queue_.size() >= limit_ && tl_scope_depth > 0 && tl_worker_of != this &&
        std::find(tl_full.begin(), tl_full.end(), this) == tl_full.end())
      tl_full.push_back(this);
    return true;
  }
  if (running_) return true;  // the running thread will drain it
  running_ = true;
  drain(lock);
  return true;
}

void Strand::fail(const char* what) {
  if (on_error_) on_error_(what);
  std::lock_guard<std::mutex> lock(mutex_);
  ++failures_;
}

void Strand::drain(std::unique_lock<std::mutex>& lock) {
  while (!queue_.empty() && !closed_) {
    Task t = std::move(queue_.front());
    queue_.pop_front();
    lock.unlock();
    runGuarded(t);
    lock.lock();
  }
  running_ = false;
  idle_.notify_all();
}

void Strand::work() {
  tl_worker_of = this;
  std::unique_lock<std::mutex> lock(mutex_);
  for (;;) {
    sleeping_ = true;
    wake_.wait(lock, [this] { return closed_ || (!held_ && !queue_.empty()); });
    sleeping_ = false;
    if (closed_) break;
    running_ = true;
    while (!queue_.empty() && !closed_) {
      Task t = std::move(queue_.front());
      queue_.pop_front();
      lock.unlock();
      runGuarded(t);
      t = nullptr;  // what the task holds (a sample) goes now, not with the next one
      lock.lock();
      ++done_;
      if (waiters_ > 0) progress_.notify_all();
    }
    running_ = false;
  }
  running_ = false;
  progress_.notify_all();
}

void Strand::release() {
  std::unique_lock<std::mutex> lock(mutex_);
  held_ = false;
  if (worker_) {
    wake_.notify_one();
    return;
  }
  drain(lock);
}

void Strand::close() {
  std::unique_lock<std::mutex> lock(mutex_);
  closing_ = true;
  closed_ = true;
  queue_.clear();
  if (worker_) {
    wake_.notify_one();
    progress_.notify_all();
    lock.unlock();
    if (thread_.joinable() && thread_.get_id() != std::this_thread::get_id()) thread_.join();
    return;
  }
  if (held_) {  // never released (a node whose start failed): nothing runs, nothing to wait for
    held_ = false;
    running_ = false;
  }
  idle_.wait(lock, [this] { return !running_; });
}

void Strand::sync() {
  if (!worker_ || tl_worker_of == this) return;
  std::unique_lock<std::mutex> lock(mutex_);
  const uint64_t target = posted_;
  ++waiters_;
  progress_.wait(lock, [&] { return closed_ || held_ || done_ >= target; });
  --waiters_;
}

bool Strand::admit() {
  if (limit_ == 0) return true;
  std::lock_guard<std::mutex> lock(mutex_);
  if (queue_.size() < limit_ || closed_) return true;
  if (tl_scope_depth == 0 || tl_worker_of == this) return false;  // pause the reader
  if (std::find(tl_full.begin(), tl_full.end(), this) == tl_full.end()) tl_full.push_back(this);
  return true;
}

bool Strand::busy() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return running_ || (!queue_.empty() && !held_);
}

long Strand::failures() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return failures_;
}

// Until the queue is down to half the limit, so that a held-back producer then runs a while
// instead of waking for every task.
void Strand::waitForRoom() {
  Strand* self = tl_worker_of;
  std::unique_lock<std::mutex> lock(mutex_);
  if (closed_ || held_ || queue_.size() < limit_) return;
  ++waiters_;
  if (self) self->waiting_for_room_ = true;
  uint64_t seen = done_;
  auto last_progress = std::chrono::steady_clock::now();
  while (!closed_ && queue_.size() > limit_ / 2) {
    if (waiting_for_room_.load()) break;       // its thread waits for room too: a cycle
    if (self && self->closing_.load()) break;  // our own component is stopping
    progress_.wait_for(lock, std::chrono::milliseconds(20));
    const auto now = std::chrono::steady_clock::now();
    if (done_ != seen) {
      seen = done_;
      last_progress = now;
    } else if (now - last_progress >= kStallLimit) {
      ++stalls_;
      Logger("runtime").warn(
          "the input queue of '", name_, "' (", queue_.size(),
          " tasks) has not moved for 10 s: its publisher stops waiting for room and goes on "
          "(the queue may now grow; is that component stuck in a callback?)");
      break;
    }
  }
  --waiters_;
  if (self) self->waiting_for_room_ = false;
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
