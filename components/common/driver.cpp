#include "driver.hpp"

#include "mcap_rows.hpp"
#include "ros2_convert.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>

#include "fusion/estimation/status.hpp"
#include "fusion/nav/rotation.hpp"
#include "fusion/runtime/launch.hpp"

namespace fusion::components {

namespace {
// How long a driver at the end of its stream waits for its readers' acknowledgments.
constexpr int kEndAckWaitS = 60;
}  // namespace

void StreamDriver::configureCommon(const std::string& stream) {
  stream_ = stream;
  const auto& p = params();
  source_ = p.getString("source");
  speed_ = p.getDouble("speed");
  wait_for_ = static_cast<int>(p.getInt("wait_for_subscribers"));
  match_timeout_s_ = p.getDouble("match_timeout_s");
  progress_period_s_ = p.getDouble("progress_period_s");
  max_jump_ns_ = std::llround(p.getDouble("max_time_jump_s") * 1e9);
  const auto& m = p.getDoubleList("mounting_rpy_deg");
  R_bs_ = nav::dcmFromEuler(
      nav::EulerZYX{m[2] * nav::kDegToRad, m[1] * nav::kDegToRad, m[0] * nav::kDegToRad});
  live_ = source_ == "ros2";
  frame_id_ = p.getString("frame_id");
  time_scale_ = p.getDouble("time_scale");
  time_offset_ns_ = std::llround(p.getDouble("time_offset_s") * 1e9);
  if (source_ == "mcap") {
    // An MCAP message is typed: its stamp, units, frames and datum are its type's. What maps a
    // table's columns (a launch file switched from a CSV file to a bag keeps them) is said to
    // have no effect, and the message's stamp is taken as it is, plus stamp_offset_s.
    time_scale_ = 1.0;
    time_offset_ns_ = std::llround(p.getDouble("stamp_offset_s") * 1e9);
    warnTableParameters();
  }
  if (source_ == "sim" && p.getString("scenario").empty())
    throw estimation::ConfigError(name() + ".parameters.scenario", "required with source sim", "");
  // A receiver's stream (gnss ubx, rtcm3, nmea) may come from a device or a TCP server instead
  // (checkSource holds the rule: exactly one of the three).
  const bool receiver = source_ == "ubx" || source_ == "rtcm3" || source_ == "nmea";
  if (source_ != "sim" && !live_ && !receiver && p.getString("file").empty())
    throw estimation::ConfigError(name() + ".parameters.file", "required with source " + source_,
                                  "");
  every(0.25, [this] { copyCounters(); });
  // A paced stream that restarts in a running vehicle resumes at the vehicle's data time: the
  // newest stamp on the launch file's estimate topics (published by other nodes) plus the wall
  // time since, times the speed. A data-paced replay (speed 0) starts at its beginning: its
  // consumers wait for it.
  rejoin_ = rejoining() && speed_ > 0;
  rejoin_listen_s_ = p.getDouble("rejoin_listen_s");
  listenToVehicle();
}

void StreamDriver::reject(const std::string& reason, const std::string& message) {
  int64_t n = 0;
  {
    std::lock_guard<std::mutex> lock(mutex_);
    n = ++rejected_[reason];
  }
  if (n <= 20)
    log().warn("rejected (", reason, "): ", message, n == 20 ? " [further ones not logged]" : "");
}

bool StreamDriver::nextRow(sensorlog::RowSource& t, int64_t& t_ns, std::vector<double>& v) {
  for (;;) {
    try {
      if (!t.next(t_ns, v)) return false;
    } catch (const sensorlog::LogFormatError& e) {
      reject("malformed", e.what());
      continue;
    }
    if (have_last_row_ && t_ns < last_row_t_) {
      reject("time_backwards", t.where() + ": time goes backwards (" + std::to_string(t_ns) +
                                   " ns after " + std::to_string(last_row_t_) + " ns)");
      continue;
    }
    if (have_last_row_ && t_ns - last_row_t_ > max_jump_ns_) {
      reject("time_jump", t.where() + ": time jumps " +
                              std::to_string(static_cast<double>(t_ns - last_row_t_) * 1e-9) +
                              " s ahead of the previous row (max_time_jump_s)");
      continue;
    }
    have_last_row_ = true;
    last_row_t_ = t_ns;
    return true;
  }
}

void StreamDriver::copyCounters() {
  counter("published") = published_.load();
  if (skipped_rejoining_.load() > 0) counter("skipped_rejoining") = skipped_rejoining_.load();
  std::map<std::string, int64_t> r;
  {
    std::lock_guard<std::mutex> lock(mutex_);
    r = rejected_;
  }
  int64_t total = 0;
  for (const auto& [k, v] : r) {
    counter("rejected_" + k) = v;
    total += v;
  }
  counter("rejected") = total;
  if (total > 0)
    setHealth(runtime::HealthStatus::kDegraded, std::to_string(total) + " input samples rejected");
  else if (finished_)
    setHealth(runtime::HealthStatus::kOk, "end of stream");
}

void StreamDriver::start() {
  started_ = true;
  if (live_) return;  // the subscription's callback publishes
  thread_ = std::thread([this] { run(); });
}

std::string StreamDriver::rosTopic(const std::string& param) const {
  return rosTopicOf(launchConfig(), name(), param);
}

runtime::QosSettings StreamDriver::rosQos() const {
  runtime::QosSettings q = runtime::ros2Qos(runtime::Direction::kSubscribe);
  q.reliable = params().getString("reliability") == "reliable";
  return q;
}

bool StreamDriver::rosSampleTime(const std_msgs::msg::Header& h, const std::string& topic,
                                 int64_t* t_ns) {
  std::string why;
  const std::string reason = ros2::checkHeader(h, frame_id_, &why);
  if (!reason.empty()) {
    reject(reason, topic + ": " + why);
    return false;
  }
  const int64_t t = rosTimeNs(h.stamp());
  if (have_last_ros_ && t <= last_ros_t_) {
    reject(t == last_ros_t_ ? "duplicate_stamp" : "time_backwards",
           topic + ": stamp " + std::to_string(t) + " ns is not after the previous sample's (" +
               std::to_string(last_ros_t_) + " ns)");
    return false;
  }
  if (have_last_ros_ && t - last_ros_t_ > max_jump_ns_) {
    reject("time_jump", topic + ": stamp " + std::to_string(t) +
                            " ns is more than max_time_jump_s " + "after the previous sample's (" +
                            std::to_string(last_ros_t_) +
                            " ns): a corrupt stamp must not make every later sample go backwards");
    return false;
  }
  *t_ns = t;
  return true;
}

void StreamDriver::stop() {
  {
    std::lock_guard<std::mutex> lock(mutex_);
    stopping_ = true;
  }
  wake_.notify_all();
  if (thread_.joinable()) thread_.join();
  if (started_) copyCounters();  // the final counts, for the heartbeat and the run's summary
  // Once, while the derived driver (which owns the file) still lives.
  if (finished_ && mcap_file_ && mcap_file_->chunksSkipped() > 0)
    setProblem("mcap chunks", mcap_file_->file() + ": " +
                                  std::to_string(mcap_file_->chunksSkipped()) +
                                  " chunk(s) could not be read and were skipped (see the "
                                  "warnings above): the replay misses their samples");
  mcap_file_ = nullptr;
  // A replay that ended without publishing anything (a header-only file, every row rejected).
  if (started_ && (finished_ || live_) && published_.load() == 0 && source_ != "sim" &&
      !verdict_given_) {
    verdict_given_ = true;
    copyCounters();
    if (live_)
      setProblem("empty stream",
                 stream_ + ": no sample taken from the ROS 2 topic " + rosTopic() + " (" +
                     std::to_string(counter("rejected")) +
                     " rejected; is its driver publishing? `fusion topics` lists the topics "
                     "seen; a reliable reader does not match a best-effort writer)");
    else
      setProblem("empty stream", stream_ + ": the replay ended without publishing a sample (" +
                                     std::to_string(counter("rejected")) +
                                     " rows rejected; see the warnings above)");
  }
}

void StreamDriver::warnTableParameters() const {
  static const char* const table[] = {
      "columns",       "units",  "time_unit", "time_scale", "time_offset_s",  "format",
      "delimiter",     "header", "comment",   "altitude",   "geoid_height_m", "vertical_velocity",
      "rtklib_quality"};
  const runtime::ComponentSpec* spec =
      runtime::ComponentRegistry::instance().find(launchConfig().components.at(name()).type);
  if (!spec) return;
  std::string unused;
  for (const auto& ps : spec->params)
    for (const char* t : table)
      if (ps.name == t && params().all().count(t) && !(params().all().at(t) == ps.default_value))
        unused += (unused.empty() ? "" : ", ") + ps.name;
  if (!unused.empty())
    log().warn("source mcap: ", unused,
               " describe(s) a table file and have no effect on MCAP messages (their stamps, units "
               "and datum are the messages' own; a clock correction is stamp_offset_s)");
}

std::unique_ptr<McapTopics> StreamDriver::openMcap(std::vector<McapTopics::Want> wants) {
  auto t = std::make_unique<McapTopics>(params().getString("file"), std::move(wants),
                                        name() + ".parameters",
                                        [this](const std::string& w) { log().warn(w); });
  mcap_file_ = t.get();
  return t;
}

std::unique_ptr<sensorlog::RowSource> StreamDriver::mcapRows(
    std::unique_ptr<McapTopics> topics, const std::vector<std::string>& fields,
    const std::map<std::string, std::string>& columns) {
  return std::make_unique<McapRows>(std::move(topics), fields, columns, time_offset_ns_);
}

StreamDriver::~StreamDriver() {
  stop();
}

bool StreamDriver::stopRequested() {
  std::lock_guard<std::mutex> lock(mutex_);
  return stopping_;
}

void StreamDriver::run() {
  using Clock = std::chrono::steady_clock;
  struct Finish {  // however run() ends: the stream is over (streaming() false)
    std::atomic<bool>& f;
    ~Finish() { f = true; }
  } finish{finished_};
  auto stopped = [this] {
    std::lock_guard<std::mutex> lock(mutex_);
    return stopping_;
  };
  try {
    waitForVehicle();
    const auto wait_end = Clock::now() + std::chrono::duration<double>(match_timeout_s_);
    while (publisherMatched() < wait_for_ && Clock::now() < wait_end) {
      std::unique_lock<std::mutex> lock(mutex_);
      if (wake_.wait_for(lock, std::chrono::milliseconds(5), [this] { return stopping_; })) return;
    }
    if (publisherMatched() < wait_for_)
      log().warn("streaming with ", publisherMatched(), " of ", wait_for_,
                 " expected subscribers after ", match_timeout_s_, " s");
    if (speed_ == 0) setFlowControl();
    const int64_t resume = rejoin_ ? resumeTime() : INT64_MIN;
    const auto wall0 = Clock::now();
    auto next_progress = wall0 + std::chrono::duration<double>(progress_period_s_);
    bool have_first = false;
    int64_t first = 0, avail = 0;
    while (!stopped() && produce(&avail)) {
      if (avail < resume) {  // rejoining: the sensor was down then
        ++skipped_rejoining_;
        continue;
      }
      if (!have_first) {
        have_first = true;
        first = resume == INT64_MIN ? avail : resume;
      }
      if (speed_ > 0) {
        const auto due = wall0 + std::chrono::nanoseconds(static_cast<int64_t>(
                                     static_cast<double>(avail - first) / speed_));
        std::unique_lock<std::mutex> lock(mutex_);
        if (wake_.wait_until(lock, due, [this] { return stopping_; })) break;
      }
      publishPrepared();
      ++published_;
      last_t_ns_ = avail;
      if (progress_period_s_ > 0 && Clock::now() >= next_progress) {
        next_progress += std::chrono::duration<double>(progress_period_s_);
        const double data_s = static_cast<double>(avail - first) * 1e-9;
        const double wall_s = std::chrono::duration<double>(Clock::now() - wall0).count();
        const int64_t len = lengthNs();
        std::ostringstream os;
        os.precision(4);
        os << stream_ << ": " << data_s << " s of data";
        if (len > 0)
          os << " of " << static_cast<double>(len) * 1e-9 << " s ("
             << 100.0 * data_s / (static_cast<double>(len) * 1e-9) << " %)";
        os << ", " << data_s / wall_s << " x real time, " << published_.load() << " published";
        log().info(os.str());
      }
    }
    // Closing deletes the writer and, with it, every sample a reader has not acknowledged yet
    // (a reader in a process that is behind, or started late and still gets the history): wait
    // for them first, bounded, and say so while it lasts.
    const auto drain0 = Clock::now();
    bool drained = false;
    bool said = false;
    while (!(drained = drainPublisher(500'000'000)) && !stopped() &&
           Clock::now() - drain0 < std::chrono::seconds(kEndAckWaitS)) {
      if (!said && Clock::now() - drain0 >= std::chrono::seconds(5)) {
        said = true;
        log().info(stream_, ": end of stream, ", published_.load(),
                   " published; a reader is still catching up: waiting up to ", kEndAckWaitS,
                   " s for its acknowledgments before closing");
      }
    }
    closePublisher(0);
    finished_ = true;
    const std::string flow = flowTimeouts() ? ", " + std::to_string(flowTimeouts()) +
                                                  " flow-control waits timed out (2 s each)"
                                            : std::string();
    if (drained)
      log().info(stream_, ": end of stream, ", published_.load(), " published", flow,
                 "; writer closed");
    else
      log().warn(stream_, ": end of stream, ", published_.load(), " published", flow,
                 "; writer closed although a reader had not acknowledged every sample (",
                 stopped() ? "stopping" : "waited " + std::to_string(kEndAckWaitS) + " s",
                 "): it may miss the last ones");
  } catch (const std::exception& e) {
    log().error(stream_, " stream failed: ", e.what());
    reject("source_error", e.what());
    closePublisher(1'000'000'000);  // its readers stop waiting for a stream that will not come
  }
}

}  // namespace fusion::components
