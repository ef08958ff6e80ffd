#pragma once
// A run as an MCAP file in MCAP's ros2 profile: the recorder's run.mcap (format: mcap or both)
// and `fusion convert`'s.
// Every recorded topic is a channel named as ROS 2 names it (/demo/imu; a ROS 2 topic
// rt/x/y -> /x/y) in its own wire type (the project's types with their IDL as ros2idl schema, the
// ROS 2 standard ones as ros2msg), so the run replays from it losslessly. With ros2_view, the
// sensor streams and estimates are also written as the standard messages a ROS 2 robot logs, so
// that Foxglove, Lichtblick or PlotJuggler show them natively:
//   Imu -> /ros/<topic> sensor_msgs/msg/Imu (FLU, frame imu_link)
//   MagneticField -> /ros/<topic> sensor_msgs/msg/MagneticField (FLU, imu_link)
//   GnssFix -> /ros/<topic> sensor_msgs/msg/NavSatFix (gps) and, when it has a velocity,
//              /ros/<topic>/velocity geometry_msgs/msg/TwistWithCovarianceStamped (ENU, gps)
//   NavState -> /ros/<topic> sensor_msgs/msg/NavSatFix of the estimate (base_link)
// (the conversions of the drivers' ROS 2 sources: components/common/ros2_convert). log_time and
// publish_time are the sample's time (its stamp: the vehicle's common time base, ns; a time
// before 0 is written as 0), the sequence its header's. The launch configuration and the
// scenarios are attachments, the run's identity a metadata record.
#include <cstdint>
#include <filesystem>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "fusion/mcap/writer.hpp"
#include "fusion/runtime/qos.hpp"
#include "fusion/runtime/wire_schema.hpp"
#include "fusion/runtime/wire_types.hpp"

namespace fusion::components {

/// rosbag2's offered_qos_profiles of a writer with these settings (its channel metadata).
std::string offeredQosProfiles(const runtime::QosSettings& q);

class McapLog {
 public:
  McapLog(const std::filesystem::path& file, mcap::Compression compression, std::size_t chunk_bytes,
          bool ros2_view);
  /// Registers a recorded topic (its DDS name and wire type); returns its handle for writes.
  std::size_t addTopic(const std::string& dds_topic, const std::string& type_name,
                       const runtime::QosSettings& qos);
  /// What to run, when the sample is written, to log it: its bytes and its ROS 2 view, taken now
  /// (the recorder may hold a sample before writing it).
  template <class T>
  std::function<void()> sample(std::size_t topic, const T& m);
  void attach(const std::string& name, const std::string& media_type, const std::string& data);
  void metadata(const std::string& name, const mcap::KeyValues& values);
  void flush() { writer_.flush(); }
  mcap::WriterStats close() { return writer_.close(); }
  const std::filesystem::path& file() const { return file_; }

 private:
  struct Topic {
    std::string type;
    uint16_t channel = 0;
    std::vector<uint16_t> view;  // the ROS 2 view's channels (0, 1 or 2)
    uint32_t count = 0;
  };
  uint16_t channel(const std::string& topic, const std::string& type,
                   const runtime::QosSettings& qos);
  void put(uint16_t ch, uint32_t seq, int64_t t_ns, const std::string& bytes);
  std::function<void()> viewOf(const Topic& t, const void* m);
  std::filesystem::path file_;
  mcap::Writer writer_;
  bool ros2_view_;
  std::vector<Topic> topics_;
};

template <class T>
std::function<void()> McapLog::sample(std::size_t topic, const T& m) {
  Topic& t = topics_[topic];
  const std::string type = runtime::WireTraits<T>::name;
  uint32_t seq = t.count++;
  int64_t stamp = 0;
  if constexpr (runtime::WireTraits<T>::fusion_header) {
    seq = static_cast<uint32_t>(m.header().seq());
    stamp = m.header().stamp_ns();
  } else if constexpr (!std::is_same_v<T, tf2_msgs::msg::TFMessage> &&
                       !std::is_same_v<T, rmw_dds_common::msg::ParticipantEntitiesInfo>) {
    stamp = runtime::rosStampNs(m.header().stamp());
  }
  std::function<void()> view = t.view.empty() ? nullptr : viewOf(t, &m);
  return [this, ch = t.channel, seq, stamp, bytes = runtime::serializeSample(type, &m),
          view = std::move(view)] {
    put(ch, seq, stamp, bytes);
    if (view) view();
  };
}

}  // namespace fusion::components
