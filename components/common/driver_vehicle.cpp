// A driver in a vehicle spread over several nodes: it hears the other nodes' components (their
// heartbeats), waits for them before its first sample, and, rejoining a running vehicle, resumes
// at the vehicle's data time. driver.cpp is the streaming itself.
#include <algorithm>
#include <chrono>

#include "driver.hpp"

namespace fusion::components {

void StreamDriver::listenToVehicle() {
  // The heartbeats of the other nodes' components: each is first published when its node has
  // started, so its readers exist by then (waitForVehicle), and they carry the vehicle's data
  // time for a rejoining driver.
  for (const std::string& topic : vehicleTimeTopics(launchConfig(), name())) {
    expected_.insert(topic);
    subscribeTopic<msg::Heartbeat>(
        topic, runtime::defaultQos(runtime::QosRole::kHealth),
        [this, topic](const msg::Heartbeat& hb) {
          {
            std::lock_guard<std::mutex> lock(mutex_);
            if (heard_.insert(topic).second && heard_.size() == expected_.size())
              wake_.notify_all();
          }
          if (rejoin_)
            for (std::size_t i = 0; i < hb.counter_names().size(); ++i)
              if (hb.counter_names()[i] == "data_time_ns" && i < hb.counter_values().size()) {
                std::lock_guard<std::mutex> lock(mutex_);
                const int64_t t = hb.counter_values()[i];
                if (t > heard_t_ns_) {
                  heard_t_ns_ = t;
                  heard_at_ = std::chrono::steady_clock::now();
                }
              }
        });
  }
}

// On the streaming thread, before the first sample of a vehicle spread over several nodes:
// until every component of the other nodes has published its first heartbeat (their readers
// exist then), bounded by match_timeout_s. Without it the readers of a node that started later
// (the master's recorder, a local filter fed by this node's synchronizer) missed the first
// samples, and the estimates depended on which process started first.
void StreamDriver::waitForVehicle() {
  using Clock = std::chrono::steady_clock;
  if (expected_.empty() || rejoin_) return;
  const auto end = Clock::now() + std::chrono::duration<double>(match_timeout_s_);
  std::unique_lock<std::mutex> lock(mutex_);
  wake_.wait_until(lock, end, [this] { return stopping_ || heard_.size() >= expected_.size(); });
  if (stopping_ || heard_.size() >= expected_.size()) return;
  std::string missing;
  for (const auto& t : expected_)
    if (!heard_.count(t)) missing += (missing.empty() ? "" : ", ") + t;
  log().warn(stream_, ": streaming although no heartbeat came in ", match_timeout_s_,
             " s (match_timeout_s) from ", missing,
             ": its readers, if it runs, miss the first samples (is its node started?)");
}

// On the streaming thread: the data time to resume at, or INT64_MIN (from the start).
int64_t StreamDriver::resumeTime() {
  using Clock = std::chrono::steady_clock;
  const auto end = Clock::now() + std::chrono::duration<double>(rejoin_listen_s_);
  std::unique_lock<std::mutex> lock(mutex_);
  while (heard_t_ns_ == INT64_MIN && !stopping_ && Clock::now() < end)
    wake_.wait_for(lock, std::chrono::milliseconds(20));
  // The other components' last heartbeats arrive together: a moment for all of them.
  const Clock::time_point soon = Clock::now() + std::chrono::milliseconds(300);
  const Clock::time_point settle =
      std::min(std::chrono::time_point_cast<Clock::duration>(end), soon);
  while (heard_t_ns_ != INT64_MIN && !stopping_ && Clock::now() < settle)
    wake_.wait_for(lock, std::chrono::milliseconds(20));
  if (heard_t_ns_ == INT64_MIN) {
    log().warn(stream_,
               ": rejoining, but no component of the running vehicle reported its data "
               "time in ",
               rejoin_listen_s_, " s: streaming from the start of the data");
    return INT64_MIN;
  }
  const double since_s = std::chrono::duration<double>(Clock::now() - heard_at_).count();
  const int64_t t = heard_t_ns_ + static_cast<int64_t>(since_s * speed_ * 1e9);
  log().info(stream_, ": rejoining the running vehicle at t = ", std::to_string(t * 1e-9),
             " s of data (the newest sample time its components report: t = ",
             std::to_string(heard_t_ns_ * 1e-9), " s); the samples before are skipped");
  return t;
}

}  // namespace fusion::components
