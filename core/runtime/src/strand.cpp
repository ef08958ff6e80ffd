#include "fusion/runtime/strand.hpp"

namespace fusion::runtime {

bool Strand::post(Task task) {
  std::unique_lock<std::mutex> lock(mutex_);
  if (closed_) return false;
  queue_.push_back(std::move(task));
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

void Strand::release() {
  std::unique_lock<std::mutex> lock(mutex_);
  held_ = false;
  drain(lock);
}

void Strand::close() {
  std::unique_lock<std::mutex> lock(mutex_);
  closed_ = true;
  queue_.clear();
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

}  // namespace fusion::runtime
