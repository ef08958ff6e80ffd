#pragma once
// A client's bounded queue of frames to send. The vehicle never waits for a client: a data
// frame that does not fit displaces the oldest data frames still waiting (a slow client sees the
// newest state, with a gap), each counted; the frame being sent is never touched. Control
// frames (serverInfo, advertise, status) are never dropped, but a client that lets more than
// `max_control` of them pile up (it sends requests and reads nothing) overflows and is closed.
// Pure and not thread-safe: the server locks it.
#include <cstddef>
#include <cstdint>
#include <deque>
#include <memory>
#include <string>

namespace fusion::live {

struct Frame {
  bool binary = true;
  bool droppable = true;  // data and time frames
  std::string head;       // the frame's own bytes: a JSON text, a time frame, a message header
  std::shared_ptr<const std::string> payload;  // a message's bytes, shared between clients
  std::size_t size() const { return head.size() + (payload ? payload->size() : 0); }
};

struct SendQueueLimits {
  std::size_t max_frames = 1000;
  std::size_t max_bytes = 8u << 20;
  std::size_t max_control = 256;
};

class SendQueue {
 public:
  explicit SendQueue(SendQueueLimits limits) : limits_(limits) {}
  struct Pushed {
    std::size_t dropped = 0;  // data frames dropped to make room (or the new one, too large)
    bool overflow = false;    // too many control frames waiting: close the client
  };
  Pushed push(Frame f);
  /// The next frame to send, taken out of the queue and held (its bytes stay put: a socket
  /// write may point into them) until done(); null when none, or one is in flight.
  const Frame* next();
  void done();
  bool inFlight() const { return in_flight_; }
  std::size_t frames() const { return frames_.size() + (in_flight_ ? 1 : 0); }
  std::size_t bytes() const { return bytes_; }
  std::size_t peakBytes() const { return peak_bytes_; }
  uint64_t dropped() const { return dropped_; }

 private:
  SendQueueLimits limits_;
  std::deque<Frame> frames_;  // waiting
  Frame current_;             // in flight
  std::size_t bytes_ = 0, peak_bytes_ = 0, control_ = 0;
  bool in_flight_ = false;
  uint64_t dropped_ = 0;
};

}  // namespace fusion::live
