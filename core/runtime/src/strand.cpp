#include "fusion/runtime/strand.hpp"

#include <chrono>

#include "fusion/runtime/flow.hpp"

namespace fusion::runtime {

thread_local int Strand::tls_running_ = 0;

bool Strand::post(Task task) {
  std::unique_lock<std::mutex> lock(mutex_);
  if (closed_) return false;
  enqueue(std::move(task));
  if (running_) return true;  // the running thread will drain it
  running_ = true;
  if (insideDds()) {
    awaitDrainLater();
    return true;
  }
  drain(lock);
  return true;
}

void Strand::finishOrDefer(std::unique_lock<std::mutex>& lock) {
  if (queue_.empty() || closed_ || !insideDds()) {
    drain(lock);
    return;
  }
  awaitDrainLater();  // running_ stays true: this thread drains it, later
}

void Strand::drainDeferred() {
  std::unique_lock<std::mutex> lock(mutex_);
  drain(lock);
}

void Strand::enqueue(Task t) {
  queue_.push_back(std::move(t));
  if (queue_.size() > peak_) peak_ = queue_.size();
}

bool Strand::waitForRoom(std::unique_lock<std::mutex>& lock) {
  const auto t0 = std::chrono::steady_clock::now();
  ++waits_;
  ++waiting_;
  const bool room = room_.wait_until(lock, t0 + std::chrono::milliseconds(kMaxWaitMs),
                                     [this] { return closed_ || queue_.size() < limit_; });
  --waiting_;
  waited_s_ += std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  if (!room) ++over_limit_;
  return !closed_;
}

void Strand::awaitRoom() {
  std::unique_lock<std::mutex> lock(mutex_);
  if (closed_ || held_ || limit_ == 0 || queue_.size() < limit_ || !running_) return;
  waitForRoom(lock);
}

bool Strand::full(std::unique_lock<std::mutex>&) const {
  return limit_ > 0 && queue_.size() >= limit_ && !held_ && tls_running_ == 0;
}

bool Strand::insideDds() {
  return flow::insideDds();
}
bool Strand::onReceiveThread() {
  return flow::onReceiveThread();
}
void Strand::awaitRoomLater() {
  flow::awaitRoomLater(this);
}
void Strand::awaitDrainLater() {
  flow::drainLater(this);
}

void Strand::fail(const char* what) {
  if (on_error_) on_error_(what);
  std::lock_guard<std::mutex> lock(mutex_);
  ++failures_;
}

void Strand::drain(std::unique_lock<std::mutex>& lock) {
  ++tls_running_;
  while (!queue_.empty() && !closed_) {
    Task t = std::move(queue_.front());
    queue_.pop_front();
    if (waiting_ > 0 && queue_.size() < limit_) room_.notify_one();
    lock.unlock();
    runGuarded(t);
    lock.lock();
  }
  --tls_running_;
  running_ = false;
  idle_.notify_all();
}

void Strand::release() {
  std::unique_lock<std::mutex> lock(mutex_);
  held_ = false;
  drain(lock);
}

void Strand::close() {
  std::unique_lock<std::mutex> lock(mutex_);
  closed_ = true;
  queue_.clear();
  room_.notify_all();
  if (held_) {  // never released (a node whose start failed): nothing runs, nothing to wait for
    held_ = false;
    running_ = false;
  }
  idle_.wait(lock, [this] { return !running_; });
}

long Strand::failures() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return failures_;
}

Strand::Stats Strand::stats() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return {limit_, peak_, waits_, dropped_, over_limit_, waited_s_};
}

}  // namespace fusion::runtime
