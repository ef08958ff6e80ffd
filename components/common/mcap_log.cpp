#include "mcap_log.hpp"

#include <algorithm>

#include "fusion/runtime/wire_schema.hpp"
#include "ros2_view.hpp"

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
  if (ros2_view_)
    for (const auto& v : ros2Views(type_name))
      t.view.push_back(channel("/ros" + name + v.suffix, v.type_name, qos));
  topics_.push_back(t);
  return topics_.size() - 1;
}

void McapLog::put(uint16_t ch, uint32_t seq, int64_t t_ns, const std::string& bytes) {
  const uint64_t t = static_cast<uint64_t>(std::max<int64_t>(t_ns, 0));
  writer_.write(ch, seq, t, t, bytes.data(), bytes.size());
}

std::function<void()> McapLog::viewOf(const Topic& t, const void* m) {
  // Each view is serialized now; the closure only writes.
  std::vector<std::string> bytes = ros2ViewBytes(t.type, m);
  const auto& h = runtime::WireTraits<msg::Imu>::name == t.type
                      ? static_cast<const msg::Imu*>(m)->header()
                  : runtime::WireTraits<msg::MagneticField>::name == t.type
                      ? static_cast<const msg::MagneticField*>(m)->header()
                  : runtime::WireTraits<msg::GnssFix>::name == t.type
                      ? static_cast<const msg::GnssFix*>(m)->header()
                      : static_cast<const msg::NavState*>(m)->header();
  const int64_t stamp = h.stamp_ns();
  const auto seq = static_cast<uint32_t>(h.seq());
  bool any = false;
  for (const auto& b : bytes)
    any = any || !b.empty();
  if (!any) return nullptr;
  return [this, ch = t.view, bytes = std::move(bytes), stamp, seq] {
    for (std::size_t i = 0; i < bytes.size() && i < ch.size(); ++i)
      if (!bytes[i].empty()) put(ch[i], seq, stamp, bytes[i]);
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
