// recorder: writes any set of the launch file's topics into a run folder in the sensor-log format
// (docs/formats/sensor-log.md), plus the effective launch configuration (launch.yaml), so every
// run can be replayed (`source: replay, file: <run folder>`) and analysed. A simulated run also
// gets its scenario (scenario_<instance>.yaml), faults.csv (the injected GNSS faults and outages)
// and truth.csv (the true trajectory and the IMU's true biases).
// Files by the topic's wire type (<name>: the topic below the vehicle, '/' -> '_'):
//   Imu, MagneticField, GnssFix -> <name>.csv (imu.csv, mag.csv, gnss.csv: replayable as they are)
//   SyncedBatch -> <name>_imu.csv, <name>_mag.csv, <name>_gnss.csv and <name>_order.csv
//                   (t_ns, stream 0 imu / 1 mag / 2 gnss / 3 gnss_raw, interpolated 0/1): the
//                   merged order; <name>_gnss_raw.csv once a raw epoch passes
//   NavState -> nav_<publisher>.csv, Heading -> heading_<publisher>.csv,
//   FilterHealth -> health_<publisher>.csv
//   GnssRaw -> <name>.csv, one row per satellite of each epoch (t_ns repeats)
// Numbers are written in their shortest exact form, so the same samples give the same bytes.
// Each topic's time is its own stream's (core/time/stream_time.hpp): a stamp that jumps ahead
// is written once another topic's time reaches it, refused if its topic goes on from where it was
// (rejected_time_jump), so a forged sample never makes the real rows "out of order".
#include <algorithm>
#include <ctime>
#include <filesystem>
#include <fstream>
#include <functional>
#include <limits>
#include <map>
#include <memory>
#include <thread>

#include "../common/log_rows.hpp"
#include "../common/mcap_log.hpp"
#include "fusion/runlog/health.hpp"
#include "fusion/runlog/nav.hpp"
#include "fusion/runtime/component.hpp"
#include "fusion/runtime/launch.hpp"
#include "fusion/sensorlog/csv.hpp"
#include "fusion/time/stream_time.hpp"
#include "recorder_spec.hpp"

namespace fusion::components {
namespace {

using runtime::ComponentSpec;
using runtime::Direction;
using runtime::QosRole;
using sensorlog::CsvWriter;
using namespace recorder;  // NOLINT: the recorder's schema and MCAP log
using namespace logrows;   // NOLINT: the sensor-log rows

class Recorder : public runtime::Component {
 public:
  static ComponentSpec describe() { return recorder::describe(); }
  ~Recorder() override {
    if (truth_.joinable()) truth_.join();  // a node whose start failed never called stop()
  }

  void configure() override {
    const auto& p = params();
    std::string run = p.getString("run_name");
    if (run.empty()) {
      const std::time_t now = std::time(nullptr);
      char buf[32];
      std::strftime(buf, sizeof buf, "%Y%m%d-%H%M%S", std::gmtime(&now));
      run = vehicle() + "-" + buf;
    }
    dir_ = std::filesystem::path(p.getString("output_dir")) / run;
    std::filesystem::create_directories(dir_);
    {
      std::ofstream f(dir_ / "launch.yaml");
      f << "# effective launch configuration of this run (" << launchConfig().file << ")\n"
        << launchConfig().effective_yaml << "\n";
      if (!f) throw std::runtime_error("cannot write " + (dir_ / "launch.yaml").string());
    }
    std::vector<std::filesystem::path> files = {dir_ / "launch.yaml"};  // what this run wrote
    std::function<void()> truth;
    if (const std::string w = writeSimulationFiles(launchConfig(), dir_,
                                                   p.getDouble("truth_rate_hz"), &files, &truth);
        !w.empty())
      log().warn(w);
    // truth.csv is written beside the run, on a thread of its own (it simulates the IMU stream
    // once more): the run does not wait for it to start; stop() waits for it.
    if (truth)
      truth_ = std::thread([this, job = std::move(truth)] {
        try {
          job();
        } catch (const std::exception& e) {
          truth_error_ = e.what();
        }
      });
    recorded_ = &counter("recorded");
    const std::string format = p.getString("format");
    csv_ = format != "mcap";
    if (format != "csv") {
      mcap::Compression c = mcap::Compression::kZstd;
      mcap::parseCompression(p.getString("mcap_compression"), &c);
      mcap_ = std::make_unique<McapLog>(dir_ / "run.mcap", c,
                                        static_cast<std::size_t>(p.getInt("mcap_chunk_kib")) * 1024,
                                        p.getBool("mcap_ros2_view"));
      mcap_->metadata("fusion_run", {{"vehicle", vehicle()},
                                     {"launch_file", launchConfig().file},
                                     {"run_folder", dir_.filename().string()}});
      // The run's other files, those this run wrote (launch.yaml; a simulation's scenarios,
      // faults.csv and truth.csv), not a reused folder's older ones: a run.mcap alone is the
      // whole run (`fusion convert` gives the folder back).
      std::sort(files.begin(), files.end());
      for (const auto& f : files)
        mcap_->attach(f.filename().string(),
                      f.extension() == ".csv" ? "text/csv" : "application/yaml", readText(f));
    }
    // Every topic a component of this file publishes: its type, QoS and publisher.
    std::map<std::string, const runtime::TopicBinding*> published;
    std::map<std::string, std::string> publisher;
    for (const auto& [inst, cc] : launchConfig().components)
      for (const auto& b : cc.topics)
        if (b.direction == Direction::kPublish && !published.count(b.topic)) {
          published[b.topic] = &b;
          publisher[b.topic] = inst;
        }
    const std::vector<std::string> topics = recordedTopics(launchConfig(), name());
    period_ns_ = recordPeriods(p, launchConfig(), name(), published);
    for (const auto& topic : topics) {
      const auto it = published.find(topic);
      if (it == published.end()) {
        std::string known;
        for (const auto& [t, b] : published)
          known += (known.empty() ? "" : ", ") + t;
        throw std::invalid_argument(name() +
                                    ".parameters.record: no component of this launch file "
                                    "publishes '" +
                                    topic + "' (published: " + known + ")");
      }
      record(topic, *it->second, publisher[topic]);
    }
    log().info("recording ", streams_, " topic(s) to ", dir_.string(),
               mcap_ ? (csv_ ? " (CSV and run.mcap)" : " (run.mcap)") : "");
    every(p.getDouble("flush_period_s"), [this] { flush(); });
  }

  // An estimator whose file stayed empty is a lasting problem of the run.
  void start() override { ran_ = true; }
  void stop() override {
    // Held jumps that another topic's time reached are written; the rest are refused.
    for (std::size_t k = 0; k < times_.size(); ++k) {
      std::vector<time::StreamTime<Deferred>::Sample> out;
      times_[k]->end(vehicleTime(k, true), out);
      for (auto& o : out)
        o.value();
    }
    report();
    flush();
    if (truth_.joinable()) {
      truth_.join();
      if (!truth_error_.empty())
        setProblem("truth", "truth.csv is incomplete: " + truth_error_);
      else if (mcap_)
        mcap_->attach("truth.csv", "text/csv", readText(dir_ / "truth.csv"));
    }
    if (mcap_) {
      try {
        const auto st = mcap_->close();
        log().info("run.mcap: ", st.messages, " messages in ", st.chunks, " chunks, ", st.bytes,
                   " bytes");
      } catch (const std::exception& e) {
        setProblem("mcap", std::string("run.mcap is incomplete: ") + e.what());
      }
    }
    if (!ran_) return;  // the node's start failed: no verdict on its outputs
    for (const auto& n : navs_)
      if (n.rows == 0)
        setProblem("empty " + n.file, n.file + " is empty: no estimate arrived on " + n.topic);
    // A run folder with rows missing is not the run: said, and the run ends non-zero.
    for (const auto& [topic, n] : lost_)
      setProblem("lost " + topic,
                 std::to_string(n) + " sample(s) of " + topic +
                     " never reached the recorder (its writer replaced them before they were "
                     "taken in): the run folder misses them; give the topic a deeper history "
                     "(qos: {" +
                     topic.substr(topic.find('/') + 1) + ": {history_depth: N}})");
  }

  // Samples a writer replaced before this reader took them in (Fast DDS's count, per topic).
  void onTopicEvent(const std::string& role, const runtime::TopicEvent& e) override {
    Component::onTopicEvent(role, e);
    if (e.kind == runtime::TopicEvent::Kind::kSampleLost && e.total > 0) lost_[role] = e.total;
  }

 private:
  // record_period_s: the first sample at or after each multiple of the period (sample time, so
  // the same samples are kept whatever the delivery timing).
  struct Thin {
    int64_t period_ns;
    int64_t next_ns = std::numeric_limits<int64_t>::min();
    bool keep(int64_t t) {
      if (t < next_ns) return false;
      const int64_t q = t >= 0 ? t / period_ns : (t - period_ns + 1) / period_ns;
      next_ns = (q + 1) * period_ns;
      return true;
    }
  };
  Thin* thinner(const std::string& topic) {
    const auto it = period_ns_.find(topic);
    if (it == period_ns_.end()) return nullptr;
    thins_.push_back(std::make_unique<Thin>(Thin{it->second}));
    return thins_.back().get();
  }
  std::map<std::string, int64_t> period_ns_;
  std::vector<std::unique_ptr<Thin>> thins_;

  template <class T, class RowFn>
  void add(const std::string& topic, const runtime::QosSettings& qos, const std::string& file,
           const std::vector<std::string>& cols, RowFn fn) {
    CsvWriter* w = open(file, cols);
    Thin* thin = thinner(topic);
    const std::size_t k = stream();
    const std::size_t mt = mcapTopic(topic, qos);
    subscribeTopic<T>(topic, qos, [this, w, fn, thin, k, mt](const T& m) {
      const int64_t t = m.header().stamp_ns();
      guarded(k, t,
              [this, w, thin, t, row = w ? fn(m) : std::vector<double>(), mc = logged(mt, m)] {
                if (thin && !thin->keep(t)) return;
                if (w) write(*w, t, row);
                if (mc) mc();
              });
    });
    ++streams_;
  }

  void record(const std::string& topic, const runtime::TopicBinding& b, const std::string& pub) {
    std::string stem = topic.substr(topic.find('/') + 1);
    std::replace(stem.begin(), stem.end(), '/', '_');
    const std::string& type = b.type_name;
    types_[topic] = type;
    using runtime::WireTraits;
    if (type == WireTraits<msg::Imu>::name) {
      add<msg::Imu>(topic, b.qos, stem + ".csv", kImuCols,
                    [](const msg::Imu& m) { return row(m); });
    } else if (type == WireTraits<msg::MagneticField>::name) {
      add<msg::MagneticField>(topic, b.qos, stem + ".csv", kMagCols,
                              [](const msg::MagneticField& m) { return row(m); });
    } else if (type == WireTraits<msg::GnssRaw>::name) {
      CsvWriter* w = open(stem + ".csv", kGnssRawCols);
      Thin* thin = thinner(topic);
      const std::size_t k = stream();
      const std::size_t mt = mcapTopic(topic, b.qos);
      subscribeTopic<msg::GnssRaw>(topic, b.qos, [this, w, thin, k, mt](const msg::GnssRaw& m) {
        guarded(k, m.header().stamp_ns(), [this, w, thin, m, mc = logged(mt, m)] {
          if (thin && !thin->keep(m.header().stamp_ns())) return;
          if (w)
            for (const auto& sat : m.satellites())
              write(*w, m.header().stamp_ns(), row(m, sat));
          if (mc) mc();
        });
      });
      ++streams_;
    } else if (type == WireTraits<msg::GnssFix>::name) {
      add<msg::GnssFix>(topic, b.qos, stem + ".csv", kGnssCols,
                        [](const msg::GnssFix& m) { return row(m); });
    } else if (type == WireTraits<msg::NavState>::name) {
      // Only estimates: a filter that is not aligned yet publishes "no estimate" markers.
      const std::string file = "nav_" + pub + ".csv";
      CsvWriter* w = open(file, runlog::navColumns());
      navs_.push_back({file, topic, 0});
      const std::size_t k = navs_.size() - 1;
      Thin* thin = thinner(topic);
      Thin* marker_thin = thinner(topic);  // the markers': their own grid, the CSV's untouched
      const std::size_t g = stream();
      const std::size_t mt = mcapTopic(topic, b.qos);
      subscribeTopic<msg::NavState>(
          topic, b.qos, [this, w, k, thin, marker_thin, g, mt](const msg::NavState& m) {
            const int64_t t = m.header().stamp_ns();
            guarded(
                g, t,
                [this, w, k, thin, marker_thin, t, est = m.status() == 0, r = row(m),
                 mc = logged(mt, m)] {
                  if (!est) {  // a "no estimate" marker: in the MCAP as published, not in the CSV
                    if (mc && (!marker_thin || marker_thin->keep(t))) mc();
                    return;
                  }
                  if (thin && !thin->keep(t)) return;
                  ++navs_[k].rows;
                  if (w) write(*w, t, r);
                  if (mc) mc();
                });
          });
      ++streams_;
    } else if (type == WireTraits<msg::Heading>::name) {
      // An attitude estimate: a file that stays empty is a problem, as for NavState.
      const std::string file = "heading_" + pub + ".csv";
      CsvWriter* w = open(file, kHeadingCols);
      navs_.push_back({file, topic, 0});
      const std::size_t k = navs_.size() - 1;
      Thin* thin = thinner(topic);
      const std::size_t g = stream();
      const std::size_t mt = mcapTopic(topic, b.qos);
      subscribeTopic<msg::Heading>(topic, b.qos, [this, w, k, thin, g, mt](const msg::Heading& m) {
        const int64_t t = m.header().stamp_ns();
        guarded(g, t, [this, w, k, thin, t, r = row(m), mc = logged(mt, m)] {
          if (thin && !thin->keep(t)) return;
          ++navs_[k].rows;
          if (w) write(*w, t, r);
          if (mc) mc();
        });
      });
      ++streams_;
    } else if (type == WireTraits<msg::FilterHealth>::name) {
      add<msg::FilterHealth>(topic, b.qos, "health_" + pub + ".csv", runlog::healthColumns(),
                             [](const msg::FilterHealth& m) { return row(m); });
    } else if (type == WireTraits<msg::SyncedBatch>::name) {
      auto s = std::make_shared<Sync>(Sync{
          open(stem + "_order.csv", {"stream", "interpolated"}), open(stem + "_imu.csv", kImuCols),
          open(stem + "_mag.csv", kMagCols), open(stem + "_gnss.csv", kGnssCols), nullptr, stem});
      const std::size_t mt = mcapTopic(topic, b.qos);
      subscribeTopic<msg::SyncedBatch>(topic, b.qos, [this, s, mt](const msg::SyncedBatch& m) {
        if (csv_)
          for (const auto& x : m.samples())
            onSync(*s, x);
        if (auto mc = logged(mt, m)) mc();
      });
      ++streams_;
    } else if (!csv_ && !mcap_) {
      return;
    } else if (mcap_ && logOnly(topic, b)) {
      // No sensor-log form (commands, raw ADC samples, the ROS 2 types): in the MCAP only.
      ++streams_;
    } else if (type != WireTraits<msg::FusionCommand>::name) {
      // Commands are not data (their effect is in the locals' estimates).
      log().warn("not recording ", topic, ": no sensor-log form for ", type);
    }
  }

  // The MCAP channel of a recorded topic (its handle), or kNone without MCAP.
  static constexpr std::size_t kNone = static_cast<std::size_t>(-1);
  std::size_t mcapTopic(const std::string& topic, const runtime::QosSettings& qos) {
    const auto it = types_.find(topic);
    return mcap_ && it != types_.end() ? mcap_->addTopic(topic, it->second, qos) : kNone;
  }
  template <class T>
  std::function<void()> logged(std::size_t mt, const T& m) {
    return mt == kNone ? nullptr : mcap_->sample(mt, m);
  }
  template <class T>
  void logAs(const std::string& topic, const runtime::QosSettings& qos) {
    const std::size_t mt = mcapTopic(topic, qos);
    subscribeTopic<T>(topic, qos, [this, mt](const T& m) { logged(mt, m)(); });
  }
  // A topic only the MCAP records: false when its type has no schema.
  bool logOnly(const std::string& topic, const runtime::TopicBinding& b) {
    using runtime::WireTraits;
    const std::string& type = b.type_name;
#define FUSION_LOG_AS(T)             \
  if (type == WireTraits<T>::name) { \
    logAs<T>(topic, b.qos);          \
    return true;                     \
  }
    FUSION_LOG_AS(msg::FusionCommand)
    FUSION_LOG_AS(msg::RawSensorSample)
    FUSION_LOG_AS(sensor_msgs::msg::Imu)
    FUSION_LOG_AS(sensor_msgs::msg::MagneticField)
    FUSION_LOG_AS(sensor_msgs::msg::NavSatFix)
    FUSION_LOG_AS(geometry_msgs::msg::TwistWithCovarianceStamped)
    FUSION_LOG_AS(geometry_msgs::msg::PoseWithCovarianceStamped)
    FUSION_LOG_AS(geometry_msgs::msg::PoseStamped)
    FUSION_LOG_AS(geometry_msgs::msg::TwistStamped)
    FUSION_LOG_AS(geometry_msgs::msg::Vector3Stamped)
    FUSION_LOG_AS(geometry_msgs::msg::PointStamped)
    FUSION_LOG_AS(geometry_msgs::msg::QuaternionStamped)
    FUSION_LOG_AS(geometry_msgs::msg::TransformStamped)
    FUSION_LOG_AS(nav_msgs::msg::Odometry)
    FUSION_LOG_AS(tf2_msgs::msg::TFMessage)
    FUSION_LOG_AS(diagnostic_msgs::msg::DiagnosticArray)
#undef FUSION_LOG_AS
    return false;
  }

  CsvWriter* open(const std::string& file, const std::vector<std::string>& cols) {
    if (!csv_) return nullptr;
    writers_.push_back(std::make_unique<CsvWriter>((dir_ / file).string(), cols));
    return writers_.back().get();
  }
  void write(CsvWriter& w, int64_t t, const std::vector<double>& v) {
    try {
      w.write(t, v);
      ++*recorded_;
    } catch (const std::invalid_argument& e) {  // time going backwards on an unsynchronized topic
      ++counter("dropped_out_of_order");
      if (++warned_ <= 10) log().warn("not recorded: ", e.what());
    }
  }
  struct Sync {
    CsvWriter *order, *imu, *mag, *gnss, *gnss_raw;  // gnss_raw opened with its first epoch
    std::string stem;
  };
  void onSync(Sync& s, const msg::SyncedSample& m) {
    const int64_t t = m.header().stamp_ns();
    double stream = -1;
    if (!m.imu().empty()) {
      stream = 0;
      write(*s.imu, t, row(m.imu()[0]));
    } else if (!m.mag().empty()) {
      stream = 1;
      write(*s.mag, t, row(m.mag()[0]));
    } else if (!m.gnss().empty()) {
      stream = 2;
      write(*s.gnss, t, row(m.gnss()[0]));
    } else if (!m.gnss_raw().empty()) {
      stream = 3;
      if (!s.gnss_raw) s.gnss_raw = open(s.stem + "_gnss_raw.csv", kGnssRawCols);
      for (const auto& sat : m.gnss_raw()[0].satellites())
        write(*s.gnss_raw, t, row(m.gnss_raw()[0], sat));
    }
    write(*s.order, t, {stream, m.interpolated() ? 1.0 : 0.0});
  }
  void flush() {
    report();
    for (auto& w : writers_)
      w->flush();
    if (mcap_) mcap_->flush();
  }

  // One stream time per recorded topic (not the synchronizer's output: it is ordered already).
  using Deferred = std::function<void()>;
  std::size_t stream() {
    time::StreamTimeConfig c;
    c.max_future_ns = kMaxFutureNs;
    times_.push_back(std::make_unique<time::StreamTime<Deferred>>(c));
    return times_.size() - 1;
  }
  // The newest time of the other topics not holding a jump themselves (every topic's at the
  // end), to corroborate k's jumps.
  int64_t vehicleTime(std::size_t k, bool any = false) const {
    int64_t v = time::StreamTime<Deferred>::kUnknown;
    for (std::size_t j = 0; j < times_.size(); ++j)
      if ((any || (j != k && times_[j]->held() == 0)) && times_[j]->hasTime())
        v = std::max(v, times_[j]->time());
    return v;
  }
  void guarded(std::size_t k, int64_t t, Deferred write_row) {
    std::vector<time::StreamTime<Deferred>::Sample> out;
    times_[k]->push(t, std::move(write_row), vehicleTime(k), out);
    for (auto& o : out)
      o.value();
    if (out.empty()) return;
    for (std::size_t j = 0; j < times_.size(); ++j) {  // k's time moved: others' jumps it reached
      if (j == k || times_[j]->held() == 0) continue;
      std::vector<time::StreamTime<Deferred>::Sample> more;
      times_[j]->corroborate(vehicleTime(j), more);
      for (auto& o : more)
        o.value();
    }
  }
  void report() {
    uint64_t refused = 0;
    for (const auto& t : times_)
      refused += t->counters().refused;
    if (refused > 0) counter("rejected_time_jump") = static_cast<int64_t>(refused);
  }
  static constexpr int64_t kMaxFutureNs = 60'000'000'000;  // as the synchronizer's max_future_s
  std::vector<std::unique_ptr<time::StreamTime<Deferred>>> times_;

  static std::string readText(const std::filesystem::path& p) {
    std::ifstream f(p, std::ios::binary);
    return std::string(std::istreambuf_iterator<char>(f), {});
  }

  std::filesystem::path dir_;
  bool csv_ = true;
  std::unique_ptr<McapLog> mcap_;
  std::map<std::string, std::string> types_;  // recorded topic -> its wire type
  std::vector<std::unique_ptr<CsvWriter>> writers_;
  struct NavFile {
    std::string file, topic;
    long rows;
  };
  std::vector<NavFile> navs_;
  std::map<std::string, int32_t> lost_;  // topic -> samples lost on the way
  bool ran_ = false;
  int streams_ = 0, warned_ = 0;
  std::thread truth_;  // writes truth.csv (configure starts it, stop joins it)
  std::string truth_error_;
  int64_t* recorded_ = nullptr;  // the counter "recorded" (looked up once, not per row)
};

}  // namespace
}  // namespace fusion::components

using fusion::components::Recorder;
FUSION_REGISTER_COMPONENT("recorder", Recorder)
