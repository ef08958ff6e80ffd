#include "fusion/live/send_queue.hpp"

#include <algorithm>

namespace fusion::live {

SendQueue::Pushed SendQueue::push(Frame f) {
  Pushed r;
  if (!f.droppable) {
    if (control_ >= limits_.max_control) {
      r.overflow = true;
      return r;
    }
    ++control_;
  } else {
    const std::size_t size = f.size();
    if (size > limits_.max_bytes) {  // could never fit
      ++dropped_;
      r.dropped = 1;
      return r;
    }
    // Drop the oldest waiting data frames (the one in flight is apart) until the new one fits.
    std::size_t i = 0;
    while ((frames() + 1 > limits_.max_frames || bytes_ + size > limits_.max_bytes) &&
           i < frames_.size()) {
      if (!frames_[i].droppable) {
        ++i;
        continue;
      }
      bytes_ -= frames_[i].size();
      frames_.erase(frames_.begin() + static_cast<std::ptrdiff_t>(i));
      ++dropped_;
      ++r.dropped;
    }
    if (frames() + 1 > limits_.max_frames || bytes_ + size > limits_.max_bytes) {
      ++dropped_;  // only control frames and the one in flight left: this one goes
      ++r.dropped;
      return r;
    }
  }
  bytes_ += f.size();
  peak_bytes_ = std::max(peak_bytes_, bytes_);
  frames_.push_back(std::move(f));
  return r;
}

const Frame* SendQueue::next() {
  if (in_flight_ || frames_.empty()) return nullptr;
  in_flight_ = true;
  current_ = std::move(frames_.front());
  frames_.pop_front();
  return &current_;
}

void SendQueue::done() {
  if (!in_flight_) return;
  in_flight_ = false;
  bytes_ -= current_.size();
  if (!current_.droppable) --control_;
  current_ = Frame{};
}

}  // namespace fusion::live
