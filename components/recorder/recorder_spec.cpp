// The recorder's description: its parameters, the topics it reads by name and the thinning
// periods it is given. recorder.cpp is the component.
#include "recorder_spec.hpp"

#include <cmath>
#include <filesystem>
#include <set>

#include <unistd.h>

#include "fusion/estimation/status.hpp"

namespace fusion::components::recorder {

using runtime::ComponentSpec;
using runtime::Direction;
using runtime::ParamSpec;

namespace {
// The topics the recorder can record: every one a component of the file publishes, but those of
// ROS 2 types (mirrors of the framework's own streams, with no sensor-log form) unless it
// writes an MCAP, their log.
std::set<std::string> recordable(const runtime::LaunchConfig& cfg, const std::string& inst) {
  const bool mcap = cfg.components.at(inst).params.getString("format") != "csv";
  std::set<std::string> published;
  for (const auto& [name, cc] : cfg.components)
    for (const auto& b : cc.topics)
      if (b.direction == Direction::kPublish && (mcap || !runtime::isRos2Type(b.type_name)))
        published.insert(b.topic);
  return published;
}
}  // namespace

// The topics `record` names (resolved), or every recordable topic for "all".
std::vector<std::string> recordedTopics(const runtime::LaunchConfig& cfg, const std::string& inst) {
  std::vector<std::string> topics;
  const std::string want = cfg.components.at(inst).params.getString("record");
  if (want == "all") {
    const std::set<std::string> published = recordable(cfg, inst);
    topics.assign(published.begin(), published.end());
  } else {
    for (const auto& t : runtime::splitList(want))
      topics.push_back(runtime::resolveTopic(t, cfg.vehicle, inst));
  }
  return topics;
}

ComponentSpec describe() {
  ComponentSpec s;
  s.subscribes_by_name = recordedTopics;
  s.summary = "records topics into a run folder in the sensor-log format, with the launch config";
  s.params = {
      ParamSpec::String("record", "all")
          .doc("comma-separated topics (relative to the vehicle, or /absolute) published by "
               "this launch file's components, or all (every topic but those of ROS 2 types)"),
      ParamSpec::String("output_dir", "runs")
          .outputPath()
          .validatedBy([](const std::string& p) -> std::string {
            // Found by `fusion check`, not after the vehicle started: the nearest existing
            // part of the path must be a writable folder.
            namespace fs = std::filesystem;
            fs::path q = p;
            while (!q.empty() && !fs::exists(q))
              q = q.parent_path();
            if (q.empty()) return "";
            if (!fs::is_directory(q))
              return q == fs::path(p) ? "is a file, not a folder"
                                      : "cannot be made: " + q.string() + " is a file";
            if (::access(q.c_str(), W_OK) != 0)
              return "cannot be written: " + q.string() + " is not writable";
            return "";
          })
          .doc("folder that holds the run folders"),
      ParamSpec::String("run_name", "")
          .doc("run folder name, one name inside output_dir (no '/', not '.' or '..'); \"\" = "
               "<vehicle>-<UTC date>-<time>"),
      ParamSpec::Double("flush_period_s", 1.0)
          .range(0.01, 3600)
          .withUnit("s")
          .doc("how often files are flushed to disk"),
      ParamSpec::Map("record_period_s")
          .doc("per topic (as in record), the period of sample time at which it is recorded: "
               "the first sample at or after each multiple (e.g. {now/nav: 0.1} records the "
               "IMU-rate nav_now at 10 Hz); topics not listed: every sample"),
      ParamSpec::String("format", "csv")
          .oneOf({"csv", "mcap", "both"})
          .doc("csv: the sensor-log files (what fusion evaluate, report and smooth read); mcap: "
               "one run.mcap (ROS 2 profile: every recorded topic in its own type, and the ROS 2 "
               "view, for Foxglove and the drivers' source mcap); both"),
      ParamSpec::String("mcap_compression", "zstd")
          .oneOf({"zstd", "lz4", "none"})
          .doc("compression of run.mcap's chunks"),
      ParamSpec::Int("mcap_chunk_kib", 1024)
          .range(1, 65536)
          .withUnit("KiB")
          .doc("a chunk of run.mcap is closed at this size of its records (and at every flush)"),
      ParamSpec::Bool("mcap_ros2_view", true)
          .doc("run.mcap also holds the sensor streams and estimates as ROS 2 standard messages "
               "under /ros/<topic> (Imu, MagneticField, NavSatFix and its velocity, the "
               "estimates as NavSatFix)"),
      ParamSpec::Double("truth_rate_hz", 100)
          .range(0, 100000)
          .withUnit("Hz")
          .doc("truth.csv rate for a simulated run (at IMU sample times; 0 = none)"),
  };
  // The run folder stays inside output_dir: a run_name with a '/' or '..' would write elsewhere.
  s.check = [](const runtime::LaunchConfig& cfg, const std::string& instance) {
    std::vector<std::pair<std::string, std::string>> problems;
    const std::string run = cfg.components.at(instance).params.getString("run_name");
    if (run == "." || run == ".." || run.find('/') != std::string::npos || run.size() > 255)
      problems.push_back({"parameters.run_name",
                          "must be one folder name inside output_dir (no '/', not '.' or '..', at "
                          "most 255 characters), got '" +
                              run.substr(0, 80) + "'"});
    // What `launch` would refuse (Recorder::configure), `check` refuses too.
    const std::set<std::string> published = recordable(cfg, instance);
    for (const auto& t : recordedTopics(cfg, instance))
      if (!published.count(t)) {
        std::string known;
        for (const auto& k : published)
          known += (known.empty() ? "" : ", ") + k;
        problems.push_back(
            {"parameters.record", "no component of this launch file publishes '" + t +
                                      "' (a heartbeat is the runtime's, not a recordable topic; "
                                      "published: " +
                                      known + ")"});
      }
    return problems;
  };
  return s;
}

std::map<std::string, int64_t> recordPeriods(
    const runtime::Params& p, const runtime::LaunchConfig& cfg, const std::string& name,
    const std::map<std::string, const runtime::TopicBinding*>& published) {
  std::map<std::string, int64_t> period_ns;
  for (const auto& [t, v] : p.getMap("record_period_s")) {
    const std::string topic = runtime::resolveTopic(t, cfg.vehicle, name);
    double period = 0;
    try {
      std::size_t used = 0;
      period = std::stod(v, &used);
      if (used != v.size()) period = 0;
    } catch (const std::exception&) {
    }
    if (!(period > 0) || !std::isfinite(period))
      throw estimation::ConfigError(name + ".parameters.record_period_s." + t,
                                    "must be a period in seconds > 0", v);
    // A topic nobody publishes is a typo; one published but not recorded (record narrowed
    // with --set) simply has nothing to thin.
    if (!published.count(topic))
      throw estimation::ConfigError(name + ".parameters.record_period_s." + t,
                                    "no component of this launch file publishes this topic", v);
    period_ns[topic] = std::llround(period * 1e9);
  }
  return period_ns;
}

}  // namespace fusion::components::recorder
