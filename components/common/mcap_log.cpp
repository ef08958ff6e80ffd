#include "mcap_log.hpp"

#include <algorithm>

#include "fusion/runtime/wire_schema.hpp"
#include "nav_state.hpp"
#include "ros2_convert.hpp"

namespace fusion::components {

std::string offeredQosProfiles(const runtime::QosSettings& q) {
  // rosbag2 (Humble) writes the rmw enums as numbers: history 1 keep last; reliability 1
  // reliable, 2 best effort; durability 1 transient local, 2 volatile; liveliness 1 automatic.
  const std::string never = "\n    sec: 9223372036\n    nsec: 854775807";
  auto duration = [&](int64_t ns) {
    return ns <= 0 ? never
                   : "\n    sec: " + std::to_string(ns / 1'000'000'000) +
                         "\n    nsec: " + std::to_string(ns % 1'000'000'000);
  };
  return "- history: 1\n  depth: " + std::to_string(q.history_depth) +
         "\n  reliability: " + (q.reliable ? "1" : "2") +
         "\n  durability: " + (q.transient_local ? "1" : "2") +
         "\n  deadline:" + duration(q.deadline_ns) + "\n  lifespan:" + never + "\n  liveliness: 1" +
         "\n  liveliness_lease_duration:" + duration(q.liveliness_lease_ns) +
         "\n  avoid_ros_namespace_conventions: false";
}

McapLog::McapLog(const std::filesystem::path& file, mcap::Compression compression,
                 std::size_t chunk_bytes, bool ros2_view)
    : file_(file),
      writer_(file.string(),
              [&] {
                mcap::WriterOptions o;
                o.compression = compression;
                o.chunk_bytes = chunk_bytes;
                o.library = "fusion recorder";
                return o;
              }()),
      ros2_view_(ros2_view) {}

uint16_t McapLog::channel(const std::string& topic, const std::string& type,
                          const runtime::QosSettings& qos) {
  runtime::WireSchema s;
  if (!runtime::wireSchema(type, &s)) throw std::invalid_argument("no MCAP schema for " + type);
  const uint16_t schema = writer_.addSchema(s.name, s.encoding, s.text);
  return writer_.addChannel(schema, topic, "cdr",
                            {{"offered_qos_profiles", offeredQosProfiles(qos)}});
}

std::size_t McapLog::addTopic(const std::string& dds_topic, const std::string& type_name,
                              const runtime::QosSettings& qos) {
  // ROS 2 names: rt/x -> /x (a ROS 2 topic), demo/imu -> /demo/imu (the project's).
  const std::string name = "/" + (dds_topic.rfind("rt/", 0) == 0 ? dds_topic.substr(3) : dds_topic);
  Topic t;
  t.type = type_name;
  t.channel = channel(name, type_name, qos);
  using runtime::WireTraits;
  if (ros2_view_) {
    if (type_name == WireTraits<msg::Imu>::name) {
      t.view = {channel("/ros" + name, WireTraits<sensor_msgs::msg::Imu>::name, qos)};
    } else if (type_name == WireTraits<msg::MagneticField>::name) {
      t.view = {channel("/ros" + name, WireTraits<sensor_msgs::msg::MagneticField>::name, qos)};
    } else if (type_name == WireTraits<msg::GnssFix>::name) {
      t.view = {channel("/ros" + name, WireTraits<sensor_msgs::msg::NavSatFix>::name, qos),
                channel("/ros" + name + "/velocity",
                        WireTraits<geometry_msgs::msg::TwistWithCovarianceStamped>::name, qos)};
    } else if (type_name == WireTraits<msg::NavState>::name) {
      t.view = {channel("/ros" + name, WireTraits<sensor_msgs::msg::NavSatFix>::name, qos)};
    }
  }
  topics_.push_back(t);
  return topics_.size() - 1;
}

void McapLog::put(uint16_t ch, uint32_t seq, int64_t t_ns, const std::string& bytes) {
  const uint64_t t = static_cast<uint64_t>(std::max<int64_t>(t_ns, 0));
  writer_.write(ch, seq, t, t, bytes.data(), bytes.size());
}

std::function<void()> McapLog::viewOf(const Topic& t, const void* m) {
  using runtime::WireTraits;
  const std::vector<uint16_t> ch = t.view;
  // Each conversion's result is serialized now; the closure only writes.
  std::vector<std::pair<uint16_t, std::string>> out;
  int64_t stamp = 0;
  uint32_t seq = 0;
  if (t.type == WireTraits<msg::Imu>::name) {
    const auto& s = *static_cast<const msg::Imu*>(m);
    sensor_msgs::msg::Imu r;
    ros2::toRos(s, "imu_link", &r);
    stamp = s.header().stamp_ns();
    seq = static_cast<uint32_t>(s.header().seq());
    out.push_back({ch[0], runtime::serializeSample(WireTraits<sensor_msgs::msg::Imu>::name, &r)});
  } else if (t.type == WireTraits<msg::MagneticField>::name) {
    const auto& s = *static_cast<const msg::MagneticField*>(m);
    sensor_msgs::msg::MagneticField r;
    ros2::toRos(s, "imu_link", &r);
    stamp = s.header().stamp_ns();
    seq = static_cast<uint32_t>(s.header().seq());
    out.push_back(
        {ch[0], runtime::serializeSample(WireTraits<sensor_msgs::msg::MagneticField>::name, &r)});
  } else if (t.type == WireTraits<msg::GnssFix>::name) {
    const auto& s = *static_cast<const msg::GnssFix*>(m);
    sensor_msgs::msg::NavSatFix r;
    ros2::toRos(s, "gps", &r);
    stamp = s.header().stamp_ns();
    seq = static_cast<uint32_t>(s.header().seq());
    out.push_back(
        {ch[0], runtime::serializeSample(WireTraits<sensor_msgs::msg::NavSatFix>::name, &r)});
    geometry_msgs::msg::TwistWithCovarianceStamped v;
    if (ros2::velocityToRos(s, "gps", &v))
      out.push_back(
          {ch[1], runtime::serializeSample(
                      WireTraits<geometry_msgs::msg::TwistWithCovarianceStamped>::name, &v)});
  } else if (t.type == WireTraits<msg::NavState>::name) {
    const auto& s = *static_cast<const msg::NavState*>(m);
    NavEstimate e;
    if (s.status() == 0 && readNavState(s, &e)) {
      sensor_msgs::msg::NavSatFix r;
      ros2::navSatFix(e.t_ns, e.s.pos, e.P.block<3, 3>(0, 0), "base_link", &r);
      r.latitude(s.lat_deg());  // the estimate's own degrees, not their round trip in radians
      r.longitude(s.lon_deg());
      r.altitude(s.alt_m());
      stamp = s.header().stamp_ns();
      seq = static_cast<uint32_t>(s.header().seq());
      out.push_back(
          {ch[0], runtime::serializeSample(WireTraits<sensor_msgs::msg::NavSatFix>::name, &r)});
    }
  }
  if (out.empty()) return nullptr;
  return [this, out = std::move(out), stamp, seq] {
    for (const auto& [c, bytes] : out)
      put(c, seq, stamp, bytes);
  };
}

void McapLog::attach(const std::string& name, const std::string& media_type,
                     const std::string& data) {
  writer_.addAttachment({0, 0, name, media_type, data});
}

void McapLog::metadata(const std::string& name, const mcap::KeyValues& values) {
  writer_.addMetadata({name, values});
}

}  // namespace fusion::components
