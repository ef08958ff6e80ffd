#pragma once
// What the imu, magnetometer and gnss drivers share: where samples come from (a scenario, a log
// or any CSV through a column mapping, digital levels), the pacing (1x real time, N x, or as fast
// as the pipeline takes it without loss), the progress line, and the bad-input accounting.
//
// Samples are produced and published on the driver's own streaming thread: it owns the source
// and the publisher and shares nothing else with the strand but atomic counters, which a strand
// timer copies into the heartbeat. A sample is published at wall time
//   start + (available_ns - first_available_ns) / speed          (speed > 0)
// or at once with lossless flow control (speed = 0: the publisher waits for acknowledgment every
// half history depth, so a slower consumer slows the replay instead of losing samples).
// A rejected input (malformed line, NaN, infinite, negative variance, time going backwards) is
// logged with its file, line and column, counted by reason (`rejected_<reason>`), never published.

#include <atomic>
#include <chrono>
#include <cmath>
#include <condition_variable>
#include <map>
#include <memory>
#include <mutex>
#include <optional>
#include <set>
#include <string>
#include <thread>
#include <vector>

#include "fusion/runtime/component.hpp"
#include "fusion/runtime/launch.hpp"
#include "fusion/sensorlog/table.hpp"
#include "fusion/sensors/error_model.hpp"
#include "fusion/sim/sensor_sim.hpp"
#include "mcap_topics.hpp"

namespace fusion::components {

using runtime::ParamSpec;

/// Unit name -> factor to SI, per quantity ("deg/s" -> pi/180). Throws ConfigError naming the
/// quantity and the known units.
double unitFactor(const std::string& quantity, const std::string& unit);

/// Parameters every driver has (source, file, mapping, speed, mounting ...) (driver_params.cpp).
std::vector<ParamSpec> commonParams(const std::string& stream,
                                    const std::vector<std::string>& sources,
                                    const std::vector<std::string>& fields);
/// The launch-time rule of every driver: source sim needs a scenario, the others a file.
std::vector<std::pair<std::string, std::string>> checkSource(const runtime::LaunchConfig& cfg,
                                                             const std::string& instance);
/// Source mcap, found by `fusion check` before the start: the file is an MCAP file with every
/// topic of `wants` in a type the driver reads (what openMcap() would refuse).
std::vector<std::pair<std::string, std::string>> checkMcap(
    const runtime::LaunchConfig& cfg, const std::string& instance,
    const std::vector<McapTopics::Want>& wants);
/// The heartbeat topics of the other nodes' components: a driver rejoining a running vehicle
/// reads the vehicle's data time from them (ComponentSpec::subscribes_by_name).
std::vector<std::string> vehicleTimeTopics(const runtime::LaunchConfig& cfg,
                                           const std::string& instance);
/// What a driver subscribes to by name: the heartbeats above, and with source ros2 its ROS 2
/// topics (the parameters `topic`, and `velocity_topic` where the driver has one, resolved as
/// ROS 2 names: "/imu/data" -> "rt/imu/data").
std::vector<std::string> driverSubscriptions(const runtime::LaunchConfig& cfg,
                                             const std::string& instance);
/// The DDS topic of a ROS 2 topic parameter of `instance`.
std::string rosTopicOf(const runtime::LaunchConfig& cfg, const std::string& instance,
                       const std::string& param);

class StreamDriver : public runtime::Component {
 public:
  ~StreamDriver() override;
  void start() override;
  void stop() override;
  /// Until the stream ended and its last samples were acknowledged (or the drain timed out).
  /// Source ros2 is an input: its end is its ROS 2 writers' (the runtime's input rules).
  bool streaming() const override { return started_ && !finished_ && !live_ && !live_device_; }
  /// A replay or a simulation ends: the node may finish once it has (Node::complete). A device
  /// or a TCP stream does not: it runs until the node is stopped.
  bool finiteSource() const override { return !live_ && !live_device_; }
  bool settled() const override { return finished_ || live_; }

 protected:
  /// Reads the common parameters; call first in configure().
  void configureCommon(const std::string& stream);
  /// Opens a replay table: `file` (a log folder -> <folder>/<stream>.csv with the native
  /// columns, or any file with `columns` / `units`) with the given fields and their SI factors.
  std::unique_ptr<sensorlog::TableReader> openTable(
      const std::string& file_in_folder, const std::vector<std::string>& fields,
      const std::map<std::string, std::string>& native_columns,
      const std::map<std::string, double>& si_factor, const std::vector<std::string>& optional);

  /// Source mcap: the topics of the `file` (an MCAP file) this driver reads, each with the wire
  /// types it accepts; throws ConfigError when the file lacks one or has it in another type.
  /// Its reader's warnings are logged, and chunks it had to skip make a lasting problem.
  std::unique_ptr<McapTopics> openMcap(std::vector<McapTopics::Want> wants);
  /// A topic of the project's own type (fusion/msg/...) as rows of its sensor-log file, read
  /// like the CSV (`fields` from their native `columns`).
  std::unique_ptr<sensorlog::RowSource> mcapRows(std::unique_ptr<McapTopics> topics,
                                                 const std::vector<std::string>& fields,
                                                 const std::map<std::string, std::string>& columns);

  /// Logs the faults a scenario injects into this sensor (they are in the run's faults.csv too).
  void logFaults(const std::vector<sim::FaultEvent>& faults) const {
    for (const auto& f : faults)
      log().info("scenario fault: ", f.sensor, " ", f.kind, " from ", f.start_ns * 1e-9, " s to ",
                 f.end_ns * 1e-9, " s ", f.detail);
  }

  /// Prepares the next sample; false at the end of the source. *available_ns: when the sample
  /// is due (its sample time, or later for a receiver with latency).
  virtual bool produce(int64_t* available_ns) = 0;
  /// Publishes the prepared sample (on the streaming thread).
  virtual void publishPrepared() = 0;
  /// Flow-control hook: the publisher(s) of the stream, at the default window
  /// (runtime::Publisher::flowControl).
  virtual void setFlowControl() = 0;
  /// The end of the stream: waits for the readers' acknowledgments, then deletes the writer so
  /// that they see the stream end (a synchronizer stops waiting for it).
  virtual bool closePublisher(int64_t timeout_ns) = 0;
  /// Waits up to timeout_ns for every matched reader to acknowledge every sample published.
  virtual bool drainPublisher(int64_t timeout_ns) = 0;
  /// Flow-control waits that ran into their timeout (a reader that did not acknowledge in time).
  virtual uint64_t flowTimeouts() const = 0;
  virtual int publisherMatched() const = 0;
  /// Total length of the source in ns of sample time, or -1 when unknown (progress line).
  virtual int64_t lengthNs() const { return -1; }

  /// Source ros2: samples arrive from a ROS 2 driver's topic, are converted in the subscription's
  /// callback and published at once (live: no pacing, no lossless wait).
  bool live() const { return live_; }
  /// The DDS topic of a ROS 2 topic parameter, and the reader QoS (ros2Qos, with `reliability`).
  std::string rosTopic(const std::string& param = "topic") const;
  runtime::QosSettings rosQos() const;
  /// The sample time of a ROS 2 message (header.stamp, then time_scale and time_offset_s), or
  /// false with the sample rejected and counted: a zero or malformed stamp, another frame_id, a
  /// time not after the previous accepted sample's (time_backwards, duplicate_stamp), or more than
  /// max_time_jump_s after it (time_jump). `topic` names the topic in the message. Commit the
  /// time with rosAccepted once the rest of the sample passed its checks.
  bool rosSampleTime(const std_msgs::msg::Header& h, const std::string& topic, int64_t* t_ns);
  /// A ROS 2 stamp on the vehicle's time base (time_scale, time_offset_s), without checks.
  /// Exact in integer ns (a Unix-time stamp is beyond a double's 2^53 ns): the scale is applied
  /// as a correction, ns + ns (scale - 1).
  int64_t rosTimeNs(const builtin_interfaces::msg::Time& t) const {
    const int64_t ns = runtime::rosStampNs(t);
    const int64_t drift =
        time_scale_ == 1.0 ? 0 : std::llround(static_cast<double>(ns) * (time_scale_ - 1.0));
    return ns + drift + time_offset_ns_;
  }
  void rosAccepted(int64_t t_ns) {
    have_last_ros_ = true;
    last_ros_t_ = t_ns;
    if (live_) ++published_;  // a replayed one (source mcap) is counted when it is published
  }
  /// Counts and logs a rejected input (thread-safe; the first 20 of each reason are logged).
  void reject(const std::string& reason, const std::string& message);
  /// Reads the next table row, rejecting malformed lines and non-finite values; false at end.
  bool nextRow(sensorlog::RowSource& t, int64_t& t_ns, std::vector<double>& values);

  /// True once stop() was called: a produce() waiting on a live source returns false.
  bool stopRequested();
  /// Set in configure() by a driver whose produce() reads a live device or server.
  bool live_device_ = false;
  /// R_bs from mounting_rpy_deg (sensor with respect to body).
  Eigen::Matrix3d mounting() const { return R_bs_; }
  const std::string& source() const { return source_; }
  std::atomic<int64_t> published_{0};
  std::atomic<int64_t> skipped_rejoining_{0};  // samples of the time the driver was down

 private:
  void run();
  void copyCounters();
  std::string stream_, source_;
  double speed_ = 1.0, progress_period_s_ = 5.0, match_timeout_s_ = 10.0;
  int wait_for_ = 1;
  Eigen::Matrix3d R_bs_ = Eigen::Matrix3d::Identity();
  std::thread thread_;
  std::mutex mutex_;
  std::condition_variable wake_;
  bool stopping_ = false;
  std::map<std::string, int64_t> rejected_;  // under mutex_
  std::atomic<bool> finished_{false}, started_{false};
  std::atomic<int64_t> last_t_ns_{INT64_MIN};
  // Rejoining: the newest data time heard from the running vehicle, and when (under mutex_).
  bool rejoin_ = false;
  double rejoin_listen_s_ = 3.0;
  int64_t heard_t_ns_ = INT64_MIN;
  std::chrono::steady_clock::time_point heard_at_;
  // The other nodes' components heard from (their heartbeat topics, under mutex_): a driver
  // streams once every one of them is up, so that no reader of the vehicle misses the start.
  std::set<std::string> heard_, expected_;
  void warnTableParameters() const;  // source mcap: the table parameters set, said unused
  void listenToVehicle();            // driver_vehicle.cpp, with the two below
  void waitForVehicle();
  int64_t resumeTime();
  bool live_ = false;
  std::string frame_id_;
  double time_scale_ = 1.0;
  int64_t time_offset_ns_ = 0;
  bool have_last_ros_ = false;
  int64_t last_ros_t_ = 0;
  bool have_last_row_ = false;
  int64_t last_row_t_ = 0, max_jump_ns_ = 0;
  bool verdict_given_ = false;  // the end-of-run check ran (stop() again from the destructor)
  const McapTopics* mcap_file_ = nullptr;  // source mcap: the file read (owned by the driver)
};

/// A driver of one output stream of type Msg: owns the publisher behind the StreamDriver hooks.
template <class Msg>
class PublishingDriver : public StreamDriver {
 protected:
  runtime::Publisher<Msg> out_;
  int64_t length_ns_ = -1;  // sample-time length of the source, -1 unknown

 private:
  void setFlowControl() override { out_.flowControl(); }
  bool closePublisher(int64_t timeout_ns) override { return out_.close(timeout_ns); }
  bool drainPublisher(int64_t timeout_ns) override { return out_.drain(timeout_ns); }
  uint64_t flowTimeouts() const override { return out_.flowTimeouts(); }
  int publisherMatched() const override { return out_.matched(); }
  int64_t lengthNs() const override { return length_ns_; }
};

/// The seed's triad calibration with a temperature term, read from parameters with a prefix:
///   <p>_bias_<u> [3], <p>_scale_factor_error_ppm [3], <p>_misalignment_mrad [6] (xy xz yx yz zx
///   zy), <p>_temperature_coefficient_<u>_per_c [3], <p>_reference_temperature_c.
/// calibrated = S raw - beta - a_T (T - T_ref)   (sensor frame, SI)
struct TriadCalibrationBlock {
  sensors::TriadCalibration cal;
  Eigen::Vector3d temp_coeff = Eigen::Vector3d::Zero();
  double ref_c = 25.0;
  static std::vector<ParamSpec> params(const std::string& prefix, const std::string& unit,
                                       const std::string& what);
  void configure(const runtime::Params& p, const std::string& prefix, const std::string& unit,
                 double to_si);
  Eigen::Vector3d apply(const Eigen::Vector3d& raw, double temperature_c) const;
};

}  // namespace fusion::components
