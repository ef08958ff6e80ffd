// A ROS 2 participant that knows nothing of the project: its types come from its own IDL of the
// ROS 2 messages (ros2_interfaces.idl, fastddsgen -typeros2), its endpoints from plain Fast DDS
// with ROS 2's default QoS (reliable, volatile, keep-last 10, no partition). It plays a robot's
// drivers and listens as a ROS 2 consumer:
//   publishes  sensor_msgs/Imu on /imu/data, MagneticField on /imu/mag, NavSatFix on /fix and
//              geometry_msgs/TwistWithCovarianceStamped on /fix_velocity, from sensor-log CSVs
//              (the framework's own conventions: FRD body, NED world), converted here by hand
//              to REP-103 (FLU, ENU), in time order, waiting for acknowledgments (lossless);
//   subscribes nav_msgs/Odometry on /<ns>/odometry/filtered, NavSatFix on /<ns>/fix/filtered,
//              tf2_msgs/TFMessage on /tf and diagnostic_msgs/DiagnosticArray on /diagnostics,
//              keeping the bytes as they came off the wire.
// Then it checks what it received (frames, unit quaternions, symmetric covariances with
// non-negative diagonals, stamps ascending), writes one captured payload of each output type
// (OUT/<type>.cdr) with what it decoded from it (OUT/<type>.json, for an independent decoder to
// compare), and prints a line per topic. Exit 0 when every output type arrived and held.
//
// Between the real samples it writes hostile ones, as a broken or malicious driver would: on
// /imu/data a zero stamp, a nanosec of 1e9, a NaN, a wrong frame_id, a stamp going backwards and
// a negative variance; on /imu/mag a wrong frame_id and a NaN; on /fix a NO_FIX and a zero
// stamp. The vehicle must refuse each (its estimates equal the reference's, checked by the
// caller) and count it by reason: the probe reads the counts from /diagnostics.
//
// With ROS2_PROBE_REALTIME=1 in the environment it plays the samples at their own pace (real
// time) instead of as fast as acknowledged, and prints the latency from writing an IMU sample
// to receiving the Odometry of the same stamp (median, p99): the hop ROS 2 input -> fused output.
//
// It also reads ros_discovery_info, as `ros2 node list` does: the vehicle's components must be
// ROS 2 nodes /NAMESPACE/<instance>, the bridge's writers among them the Odometry writer it
// matched.
//
// usage: ros2_probe DOMAIN LOG_FOLDER OUT_FOLDER NAMESPACE
#include <fastdds/rtps/transport/UDPv4TransportDescriptor.h>
#include <fastrtps/rtps/common/InstanceHandle.h>
#include <fastrtps/utils/IPLocator.h>
#include <fastdds/dds/domain/DomainParticipant.hpp>
#include <fastdds/dds/domain/DomainParticipantFactory.hpp>
#include <fastdds/dds/publisher/DataWriter.hpp>
#include <fastdds/dds/publisher/Publisher.hpp>
#include <fastdds/dds/subscriber/DataReader.hpp>
#include <fastdds/dds/subscriber/DataReaderListener.hpp>
#include <fastdds/dds/subscriber/SampleInfo.hpp>
#include <fastdds/dds/subscriber/Subscriber.hpp>
#include <fastdds/dds/topic/Topic.hpp>
#include <fastdds/dds/topic/TopicDataType.hpp>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <functional>
#include <iostream>
#include <map>
#include <mutex>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "ros2_interfaces.h"
#include "ros2_interfacesPubSubTypes.h"

namespace fdds = eprosima::fastdds::dds;
using eprosima::fastrtps::rtps::SerializedPayload_t;

namespace {

// ---- CSV (the sensor-log format: a header line, then numbers) ----
std::vector<std::vector<double>> readCsv(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw std::runtime_error("cannot read " + path);
  std::string line;
  std::getline(in, line);
  std::vector<std::vector<double>> rows;
  while (std::getline(in, line)) {
    std::vector<double> r;
    std::stringstream ss(line);
    for (std::string cell; std::getline(ss, cell, ',');)
      r.push_back(std::strtod(cell.c_str(), nullptr));
    rows.push_back(r);
  }
  return rows;
}

builtin_interfaces::msg::Time stamp(int64_t ns) {
  builtin_interfaces::msg::Time t;
  t.sec(static_cast<int32_t>(ns / 1000000000));
  t.nanosec(static_cast<uint32_t>(ns % 1000000000));
  return t;
}
int64_t ns(const builtin_interfaces::msg::Time& t) {
  return int64_t{t.sec()} * 1000000000 + t.nanosec();
}
geometry_msgs::msg::Vector3 v3(double x, double y, double z) {
  geometry_msgs::msg::Vector3 v;
  v.x(x);
  v.y(y);
  v.z(z);
  return v;
}

// ---- A type support that keeps a sample's bytes as they came (encapsulation included) ----
struct Bytes {
  std::vector<unsigned char> data;
};
class RawType : public fdds::TopicDataType {
 public:
  explicit RawType(const std::string& name) {
    setName(name.c_str());
    m_typeSize = 1 << 20;
    m_isGetKeyDefined = false;
  }
  bool serialize(void*, SerializedPayload_t*) override { return false; }
  bool deserialize(SerializedPayload_t* p, void* data) override {
    auto* b = static_cast<Bytes*>(data);
    b->data.assign(p->data, p->data + p->length);
    return true;
  }
  std::function<uint32_t()> getSerializedSizeProvider(void*) override {
    return [] { return 0u; };
  }
  void* createData() override { return new Bytes(); }
  void deleteData(void* d) override { delete static_cast<Bytes*>(d); }
  bool getKey(void*, eprosima::fastrtps::rtps::InstanceHandle_t*, bool) override { return false; }
};

// Bytes -> a generated type, through its own PubSubType.
template <class T, class PubSub>
bool decode(const std::vector<unsigned char>& bytes, T* out) {
  PubSub ts;
  SerializedPayload_t p(static_cast<uint32_t>(bytes.size()));
  std::memcpy(p.data, bytes.data(), bytes.size());
  p.length = static_cast<uint32_t>(bytes.size());
  return ts.deserialize(&p, out);
}

struct Captured {
  std::mutex m;
  std::vector<std::vector<unsigned char>> samples;
  std::vector<std::chrono::steady_clock::time_point> at;  // when each came
};
class Keep : public fdds::DataReaderListener {
 public:
  explicit Keep(Captured* c) : c_(c) {}
  void on_data_available(fdds::DataReader* r) override {
    Bytes b;
    fdds::SampleInfo info;
    while (r->take_next_sample(&b, &info) == ReturnCode_t::RETCODE_OK)
      if (info.valid_data) {
        std::lock_guard<std::mutex> lock(c_->m);
        c_->samples.push_back(b.data);
        c_->at.push_back(std::chrono::steady_clock::now());
      }
  }

 private:
  Captured* c_;
};

// ---- JSON of what the probe decoded ----
std::string num(double v) {
  char b[40];
  std::snprintf(b, sizeof b, "%.17g", v);
  return b;
}
template <std::size_t N>
std::string arr(const std::array<double, N>& a) {
  std::string s = "[";
  for (std::size_t i = 0; i < N; ++i)
    s += (i ? "," : "") + num(a[i]);
  return s + "]";
}
std::string vec(const geometry_msgs::msg::Vector3& v) {
  return "{\"x\":" + num(v.x()) + ",\"y\":" + num(v.y()) + ",\"z\":" + num(v.z()) + "}";
}
std::string point(const geometry_msgs::msg::Point& v) {
  return "{\"x\":" + num(v.x()) + ",\"y\":" + num(v.y()) + ",\"z\":" + num(v.z()) + "}";
}
std::string quat(const geometry_msgs::msg::Quaternion& q) {
  return "{\"x\":" + num(q.x()) + ",\"y\":" + num(q.y()) + ",\"z\":" + num(q.z()) +
         ",\"w\":" + num(q.w()) + "}";
}
std::string str(const std::string& s) {
  std::string o = "\"";
  for (char c : s) {
    if (c == '"' || c == '\\') o += '\\';
    o += c;
  }
  return o + "\"";
}
std::string header(const std_msgs::msg::Header& h) {
  return "{\"stamp\":{\"sec\":" + std::to_string(h.stamp().sec()) +
         ",\"nanosec\":" + std::to_string(h.stamp().nanosec()) +
         "},\"frame_id\":" + str(h.frame_id()) + "}";
}
std::string json(const nav_msgs::msg::Odometry& m) {
  return "{\"header\":" + header(m.header()) + ",\"child_frame_id\":" + str(m.child_frame_id()) +
         ",\"pose\":{\"pose\":{\"position\":" + point(m.pose().pose().position()) +
         ",\"orientation\":" + quat(m.pose().pose().orientation()) +
         "},\"covariance\":" + arr(m.pose().covariance()) +
         "},\"twist\":{\"twist\":{\"linear\":" + vec(m.twist().twist().linear()) +
         ",\"angular\":" + vec(m.twist().twist().angular()) +
         "},\"covariance\":" + arr(m.twist().covariance()) + "}}";
}
std::string json(const sensor_msgs::msg::NavSatFix& m) {
  return "{\"header\":" + header(m.header()) +
         ",\"status\":{\"status\":" + std::to_string(int(m.status().status())) +
         ",\"service\":" + std::to_string(m.status().service()) +
         "},\"latitude\":" + num(m.latitude()) + ",\"longitude\":" + num(m.longitude()) +
         ",\"altitude\":" + num(m.altitude()) +
         ",\"position_covariance\":" + arr(m.position_covariance()) +
         ",\"position_covariance_type\":" + std::to_string(int(m.position_covariance_type())) + "}";
}
std::string json(const tf2_msgs::msg::TFMessage& m) {
  std::string s = "{\"transforms\":[";
  for (std::size_t i = 0; i < m.transforms().size(); ++i) {
    const auto& t = m.transforms()[i];
    s += std::string(i ? "," : "") + "{\"header\":" + header(t.header()) +
         ",\"child_frame_id\":" + str(t.child_frame_id()) +
         ",\"transform\":{\"translation\":" + vec(t.transform().translation()) +
         ",\"rotation\":" + quat(t.transform().rotation()) + "}}";
  }
  return s + "]}";
}
std::string json(const diagnostic_msgs::msg::DiagnosticArray& m) {
  std::string s = "{\"header\":" + header(m.header()) + ",\"status\":[";
  for (std::size_t i = 0; i < m.status().size(); ++i) {
    const auto& st = m.status()[i];
    s += std::string(i ? "," : "") + "{\"level\":" + std::to_string(int(st.level())) +
         ",\"name\":" + str(st.name()) + ",\"message\":" + str(st.message()) +
         ",\"hardware_id\":" + str(st.hardware_id()) + ",\"values\":[";
    for (std::size_t k = 0; k < st.values().size(); ++k)
      s += std::string(k ? "," : "") + "{\"key\":" + str(st.values()[k].key()) +
           ",\"value\":" + str(st.values()[k].value()) + "}";
    s += "]}";
  }
  return s + "]}";
}

template <std::size_t N>
bool symmetricWithNonNegativeDiagonal(const std::array<double, N>& c) {
  const std::size_t n = N == 36 ? 6 : 3;
  for (std::size_t i = 0; i < n; ++i) {
    if (!(c[i * n + i] >= 0 || c[i * n + i] == -1)) return false;
    for (std::size_t j = 0; j < n; ++j)
      if (c[i * n + j] != c[j * n + i]) return false;
  }
  return true;
}
bool unit(const geometry_msgs::msg::Quaternion& q) {
  return std::abs(q.x() * q.x() + q.y() * q.y() + q.z() * q.z() + q.w() * q.w() - 1) < 1e-9;
}

void writeFile(const std::string& path, const std::string& text) {
  std::ofstream(path, std::ios::binary) << text;
}

}  // namespace

int main(int argc, char** argv) {
  if (argc != 5) {
    std::fprintf(stderr, "usage: ros2_probe DOMAIN LOG_FOLDER OUT_FOLDER NAMESPACE\n");
    return 2;
  }
  const int domain = std::atoi(argv[1]);
  const std::string logs = argv[2], out = argv[3], ns_name = argv[4];
  const auto imu = readCsv(logs + "/imu.csv"), mag = readCsv(logs + "/mag.csv"),
             gnss = readCsv(logs + "/gnss.csv");

  // Loopback only (the framework's rule for tests): UDP on 127.0.0.1, discovery through it.
  auto* factory = fdds::DomainParticipantFactory::get_instance();
  fdds::DomainParticipantQos pq = fdds::PARTICIPANT_QOS_DEFAULT;
  pq.name("ros2_probe");
  pq.transport().use_builtin_transports = false;
  auto udp = std::make_shared<eprosima::fastdds::rtps::UDPv4TransportDescriptor>();
  udp->interfaceWhiteList.push_back("127.0.0.1");
  pq.transport().user_transports.push_back(udp);
  eprosima::fastrtps::rtps::Locator_t peer;
  eprosima::fastrtps::rtps::IPLocator::setIPv4(peer, "127.0.0.1");
  pq.wire_protocol().builtin.initialPeersList.push_back(peer);
  // What a ROS 2 participant announces (rmw_fastrtps): its enclave in the user data.
  const std::string enclave = "enclave=/;";
  pq.user_data().data_vec(
      std::vector<eprosima::fastrtps::rtps::octet>(enclave.begin(), enclave.end()));
  // Two participants, as a ROS 2 driver and a ROS 2 consumer would be: the drivers' with the
  // generated types, the consumer's with the byte-keeping type of the same names.
  fdds::DomainParticipant* dp = factory->create_participant(domain, pq);
  pq.name("ros2_probe_listener");
  fdds::DomainParticipant* lp = factory->create_participant(domain, pq);
  if (!dp || !lp) return 1;
  fdds::Publisher* pub = dp->create_publisher(fdds::PUBLISHER_QOS_DEFAULT);
  fdds::Subscriber* sub = lp->create_subscriber(fdds::SUBSCRIBER_QOS_DEFAULT);

  // ROS 2's default profile: reliable, volatile, keep-last 10.
  fdds::DataWriterQos wq = fdds::DATAWRITER_QOS_DEFAULT;
  wq.reliability().kind = fdds::RELIABLE_RELIABILITY_QOS;
  wq.durability().kind = fdds::VOLATILE_DURABILITY_QOS;
  wq.history().kind = fdds::KEEP_LAST_HISTORY_QOS;
  wq.history().depth = 10;
  // Acknowledgments come back on heartbeats: every 5 ms instead of Fast DDS's 3 s, so that waiting
  // for them (lossless play) does not wait seconds per sample.
  wq.reliable_writer_qos().times.heartbeatPeriod = eprosima::fastrtps::Duration_t(0, 5'000'000);
  fdds::DataReaderQos rq = fdds::DATAREADER_QOS_DEFAULT;
  rq.reliability().kind = fdds::RELIABLE_RELIABILITY_QOS;
  rq.durability().kind = fdds::VOLATILE_DURABILITY_QOS;
  rq.history().kind = fdds::KEEP_LAST_HISTORY_QOS;
  rq.history().depth = 10;

  auto writer = [&](fdds::TopicDataType* t, const std::string& topic) {
    fdds::TypeSupport ts(t);
    ts.register_type(dp);
    return pub->create_datawriter(
        dp->create_topic(topic, ts.get_type_name(), fdds::TOPIC_QOS_DEFAULT), wq);
  };
  fdds::DataWriter* w_imu = writer(new sensor_msgs::msg::ImuPubSubType(), "rt/imu/data");
  fdds::DataWriter* w_mag = writer(new sensor_msgs::msg::MagneticFieldPubSubType(), "rt/imu/mag");
  fdds::DataWriter* w_fix = writer(new sensor_msgs::msg::NavSatFixPubSubType(), "rt/fix");
  fdds::DataWriter* w_vel =
      writer(new geometry_msgs::msg::TwistWithCovarianceStampedPubSubType(), "rt/fix_velocity");

  struct Out {
    std::string file, type, topic;
    Captured captured;
    std::unique_ptr<Keep> listener;
    fdds::DataReader* reader = nullptr;
  };
  std::vector<std::unique_ptr<Out>> outs;
  auto reader = [&](const std::string& file, const std::string& type, const std::string& topic) {
    auto o = std::make_unique<Out>();
    o->file = file;
    o->type = type;
    o->topic = topic;
    o->listener = std::make_unique<Keep>(&o->captured);
    fdds::TypeSupport ts(new RawType(type));
    ts.register_type(lp);
    o->reader = sub->create_datareader(lp->create_topic(topic, type, fdds::TOPIC_QOS_DEFAULT), rq,
                                       o->listener.get());
    outs.push_back(std::move(o));
  };
  reader("odometry", "nav_msgs::msg::dds_::Odometry_", "rt/" + ns_name + "/odometry/filtered");
  reader("navsatfix", "sensor_msgs::msg::dds_::NavSatFix_", "rt/" + ns_name + "/fix/filtered");
  reader("tf", "tf2_msgs::msg::dds_::TFMessage_", "rt/tf");
  reader("diagnostics", "diagnostic_msgs::msg::dds_::DiagnosticArray_", "rt/diagnostics");
  // ros_discovery_info: reliable, transient local, keep-last 1 (rmw_dds_common's QoS).
  Captured discovery;
  Keep discovery_listener(&discovery);
  {
    fdds::TypeSupport ts(new RawType("rmw_dds_common::msg::dds_::ParticipantEntitiesInfo_"));
    ts.register_type(lp);
    fdds::DataReaderQos dq = rq;
    dq.durability().kind = fdds::TRANSIENT_LOCAL_DURABILITY_QOS;
    dq.history().depth = 1;
    sub->create_datareader(lp->create_topic("ros_discovery_info",
                                            "rmw_dds_common::msg::dds_::ParticipantEntitiesInfo_",
                                            fdds::TOPIC_QOS_DEFAULT),
                           dq, &discovery_listener);
  }

  // The vehicle's readers first (a volatile writer's samples before a match are lost).
  const auto t0 = std::chrono::steady_clock::now();
  for (fdds::DataWriter* w : {w_imu, w_mag, w_fix, w_vel}) {
    fdds::PublicationMatchedStatus st;
    while (w->get_publication_matched_status(st) == ReturnCode_t::RETCODE_OK &&
           st.current_count == 0) {
      if (std::chrono::steady_clock::now() - t0 > std::chrono::seconds(30)) {
        std::fprintf(stderr, "probe: no subscriber on %s after 30 s\n",
                     w->get_topic()->get_name().c_str());
        return 1;
      }
      std::this_thread::sleep_for(std::chrono::milliseconds(20));
    }
  }

  // The vehicle as ROS 2 nodes: every component a node of the namespace, the bridge's writers
  // among them the Odometry writer the probe's reader matched.
  bool nodes_ok = false;
  std::string nodes_seen;
  for (int tries = 0; tries < 100 && !nodes_ok; ++tries) {
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
    std::vector<std::vector<unsigned char>> infos;
    {
      std::lock_guard<std::mutex> lock(discovery.m);
      infos = discovery.samples;
    }
    // The Odometry writer the probe's reader matched (Fast DDS 2.9 reports it in the matched
    // status; get_matched_publications is not implemented there).
    fdds::SubscriptionMatchedStatus matched;
    outs[0]->reader->get_subscription_matched_status(matched);
    std::vector<std::array<unsigned char, 16>> odom_writers;
    if (matched.total_count > 0) {
      eprosima::fastrtps::rtps::GUID_t g;
      eprosima::fastrtps::rtps::iHandle2GUID(g, matched.last_publication_handle);
      std::array<unsigned char, 16> b{};
      std::memcpy(b.data(), g.guidPrefix.value, 12);
      std::memcpy(b.data() + 12, g.entityId.value, 4);
      odom_writers.push_back(b);
    }
    bool imu_node = false, bridge_node = false;
    nodes_seen.clear();
    for (const auto& bytes : infos) {
      rmw_dds_common::msg::ParticipantEntitiesInfo info;
      if (!decode<rmw_dds_common::msg::ParticipantEntitiesInfo,
                  rmw_dds_common::msg::ParticipantEntitiesInfoPubSubType>(bytes, &info))
        continue;
      for (const auto& n : info.node_entities_info_seq()) {
        const std::string space = n.node_namespace().to_string(), name = n.node_name().to_string();
        nodes_seen += " " + space + "/" + name;
        if (space != "/" + ns_name) continue;
        if (name == "imu" && !n.reader_gid_seq().empty()) imu_node = true;
        if (name == "bridge")
          for (const auto& w : n.writer_gid_seq())
            for (const auto& o : odom_writers)
              if (std::equal(o.begin(), o.end(), w.data().begin())) bridge_node = true;
      }
    }
    nodes_ok = imu_node && bridge_node;
  }
  std::printf("probe: %s ros_discovery_info: ROS 2 nodes%s\n", nodes_ok ? "OK  " : "FAIL",
              nodes_seen.c_str());

  // The drivers: every sample in time order, FRD -> FLU (y, z negated), NED -> ENU.
  const bool realtime = std::getenv("ROS2_PROBE_REALTIME") != nullptr;
  std::map<int64_t, std::chrono::steady_clock::time_point> imu_written;
  const auto play0 = std::chrono::steady_clock::now();
  const double first_t = imu.empty() ? 0 : imu[0][0];
  std::size_t i = 0, m = 0, g = 0;
  int since_ack = 0;
  const eprosima::fastrtps::Duration_t ack_wait(10, 0);
  auto settle = [&](fdds::DataWriter* w) {
    if (realtime) return;
    if (++since_ack >= 4) {  // before keep-last 10 could overwrite an unacknowledged sample
      for (fdds::DataWriter* x : {w_imu, w_mag, w_fix, w_vel})
        x->wait_for_acknowledgments(ack_wait);
      since_ack = 0;
    }
    (void)w;
  };
  // The hostile samples, each written after the real sample of the same index.
  int64_t last_imu_ns = 0;
  auto hostileImu = [&](std::size_t k) {
    static const char* const kinds[] = {"zero_stamp", "malformed_stamp", "non_finite",
                                        "frame_id",   "time_backwards",  "bad_covariance"};
    if (k % 900 != 450 || k / 900 >= 6) return;
    const std::string kind = kinds[k / 900];
    sensor_msgs::msg::Imu s;
    s.header().stamp(stamp(last_imu_ns + 1000));
    s.header().frame_id("imu_link");
    s.orientation_covariance({-1, 0, 0, 0, 0, 0, 0, 0, 0});
    s.angular_velocity(v3(0.1, 0.2, 0.3));
    s.linear_acceleration(v3(0, 0, 9.8));
    if (kind == "zero_stamp") s.header().stamp(stamp(0));
    if (kind == "malformed_stamp") {
      builtin_interfaces::msg::Time t = stamp(last_imu_ns);
      t.nanosec(1000000000u);
      s.header().stamp(t);
    }
    if (kind == "non_finite") s.angular_velocity(v3(NAN, 0, 0));
    if (kind == "frame_id") s.header().frame_id("other_imu");
    if (kind == "time_backwards") s.header().stamp(stamp(last_imu_ns - 5000000));
    if (kind == "bad_covariance") s.angular_velocity_covariance({-2, 0, 0, 0, 1, 0, 0, 0, 1});
    w_imu->write(&s);
    std::printf("probe: hostile Imu (%s) after t = %lld ns\n", kind.c_str(),
                static_cast<long long>(last_imu_ns));
  };
  while (i < imu.size() || m < mag.size() || g < gnss.size()) {
    const double ti = i < imu.size() ? imu[i][0] : 1e300, tm = m < mag.size() ? mag[m][0] : 1e300,
                 tg = g < gnss.size() ? gnss[g][0] : 1e300;
    if (realtime)
      std::this_thread::sleep_until(
          play0 + std::chrono::nanoseconds(static_cast<int64_t>(std::min({ti, tm, tg}) - first_t)));
    if (ti <= tm && ti <= tg) {
      const auto& r = imu[i++];
      if (realtime) imu_written[static_cast<int64_t>(r[0])] = std::chrono::steady_clock::now();
      sensor_msgs::msg::Imu s;
      s.header().stamp(stamp(static_cast<int64_t>(r[0])));
      s.header().frame_id("imu_link");
      s.orientation_covariance({-1, 0, 0, 0, 0, 0, 0, 0, 0});  // no orientation
      s.angular_velocity(v3(r[1], -r[2], -r[3]));
      s.angular_velocity_covariance({-1, 0, 0, 0, 0, 0, 0, 0, 0});  // not provided
      s.linear_acceleration(v3(r[4], -r[5], -r[6]));
      // linear_acceleration_covariance all zeros: unknown
      w_imu->write(&s);
      last_imu_ns = static_cast<int64_t>(r[0]);
      hostileImu(i - 1);
      settle(w_imu);
    } else if (tm <= tg) {
      const auto& r = mag[m++];
      sensor_msgs::msg::MagneticField s;
      s.header().stamp(stamp(static_cast<int64_t>(r[0])));
      s.header().frame_id("imu_link");
      s.magnetic_field(v3(r[1] * 1e-6, -r[2] * 1e-6, -r[3] * 1e-6));  // uT -> T
      w_mag->write(&s);
      if (m == 1000 || m == 2000) {  // another sensor's frame; a NaN
        sensor_msgs::msg::MagneticField h = s;
        h.header().stamp(stamp(static_cast<int64_t>(r[0]) + 1000));
        if (m == 1000)
          h.header().frame_id("base_link");
        else
          h.magnetic_field(v3(0, NAN, 0));
        w_mag->write(&h);
      }
      settle(w_mag);
    } else {
      const auto& r = gnss[g++];
      // t, lat, lon, alt, vel N E D, std N E D, std vN vE vD, fix_type, num_sats
      geometry_msgs::msg::TwistWithCovarianceStamped v;
      v.header().stamp(stamp(static_cast<int64_t>(r[0])));
      v.header().frame_id("gps");
      v.twist().twist().linear(v3(r[5], r[4], -r[6]));
      std::array<double, 36> c{};
      c[0] = r[11] * r[11];
      c[7] = r[10] * r[10];
      c[14] = r[12] * r[12];
      c[21] = c[28] = c[35] = -1;
      v.twist().covariance(c);
      w_vel->write(&v);
      sensor_msgs::msg::NavSatFix f;
      f.header() = v.header();
      f.status().status(r[13] > 0 ? 0 : -1);
      f.status().service(1);
      f.latitude(r[1]);
      f.longitude(r[2]);
      f.altitude(r[3]);
      f.position_covariance({r[8] * r[8], 0, 0, 0, r[7] * r[7], 0, 0, 0, r[9] * r[9]});
      f.position_covariance_type(2);  // DIAGONAL_KNOWN
      w_fix->write(&f);
      if (g == 200 || g == 400) {  // a receiver without a fix; one that does not stamp
        sensor_msgs::msg::NavSatFix h = f;
        h.header().stamp(stamp(static_cast<int64_t>(r[0]) + 1000));
        if (g == 200)
          h.status().status(-1);
        else
          h.header().stamp(stamp(0));
        w_fix->write(&h);
      }
      settle(w_fix);
    }
  }
  for (fdds::DataWriter* x : {w_imu, w_mag, w_fix, w_vel})
    x->wait_for_acknowledgments(ack_wait);
  std::printf("probe: published %zu Imu, %zu MagneticField, %zu NavSatFix and velocities\n",
              imu.size(), mag.size(), gnss.size());
  std::fflush(stdout);
  // The end of the drivers' streams: the vehicle's drivers see their writers go.
  for (fdds::DataWriter* x : {w_imu, w_mag, w_fix, w_vel})
    pub->delete_datawriter(x);

  // Listen until the vehicle's odometry writer is gone (it ended) or 90 s passed.
  const auto t1 = std::chrono::steady_clock::now();
  for (;;) {
    fdds::SubscriptionMatchedStatus st;
    outs[0]->reader->get_subscription_matched_status(st);
    if (st.total_count > 0 && st.current_count == 0) break;
    if (std::chrono::steady_clock::now() - t1 > std::chrono::seconds(90)) break;
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
  }

  if (realtime) {  // IMU written -> Odometry of its stamp received
    std::vector<double> lat_us;
    std::lock_guard<std::mutex> lock(outs[0]->captured.m);
    for (std::size_t k = 0; k < outs[0]->captured.samples.size(); ++k) {
      nav_msgs::msg::Odometry o;
      if (!decode<nav_msgs::msg::Odometry, nav_msgs::msg::OdometryPubSubType>(
              outs[0]->captured.samples[k], &o))
        continue;
      auto it = imu_written.find(ns(o.header().stamp()));
      if (it != imu_written.end())
        lat_us.push_back(
            std::chrono::duration<double, std::micro>(outs[0]->captured.at[k] - it->second)
                .count());
    }
    std::sort(lat_us.begin(), lat_us.end());
    if (!lat_us.empty())
      std::printf(
          "probe: latency /imu/data -> Odometry of the same stamp: %zu samples, median "
          "%.0f us, p90 %.0f us, p99 %.0f us\n",
          lat_us.size(), lat_us[lat_us.size() / 2], lat_us[lat_us.size() * 9 / 10],
          lat_us[lat_us.size() * 99 / 100]);
  }
  bool ok = nodes_ok;
  for (auto& o : outs) {
    std::vector<std::vector<unsigned char>> samples;
    {
      std::lock_guard<std::mutex> lock(o->captured.m);
      samples = o->captured.samples;
    }
    std::string problem, decoded;
    int64_t last = INT64_MIN;
    for (std::size_t k = 0; k < samples.size() && problem.empty(); ++k) {
      const auto& b = samples[k];
      if (b.size() < 4 || b[0] != 0x00 || b[1] != 0x01 || b[2] != 0 || b[3] != 0)
        problem = "sample " + std::to_string(k) + ": not plain little-endian CDR (00 01 00 00)";
      int64_t t = 0;
      std::string j;
      if (o->file == "odometry") {
        nav_msgs::msg::Odometry s;
        if (!decode<nav_msgs::msg::Odometry, nav_msgs::msg::OdometryPubSubType>(b, &s))
          problem = "does not decode";
        else if (s.header().frame_id() != "map" || s.child_frame_id() != "base_link")
          problem = "frames " + s.header().frame_id() + " -> " + s.child_frame_id();
        else if (!unit(s.pose().pose().orientation()))
          problem = "orientation not a unit quaternion";
        else if (!symmetricWithNonNegativeDiagonal(s.pose().covariance()) ||
                 !symmetricWithNonNegativeDiagonal(s.twist().covariance()))
          problem = "a covariance not symmetric or with a negative variance";
        t = ns(s.header().stamp());
        j = json(s);
      } else if (o->file == "navsatfix") {
        sensor_msgs::msg::NavSatFix s;
        if (!decode<sensor_msgs::msg::NavSatFix, sensor_msgs::msg::NavSatFixPubSubType>(b, &s))
          problem = "does not decode";
        else if (!(std::abs(s.latitude()) <= 90) ||
                 !symmetricWithNonNegativeDiagonal(s.position_covariance()))
          problem = "latitude or covariance";
        t = ns(s.header().stamp());
        j = json(s);
      } else if (o->file == "tf") {
        tf2_msgs::msg::TFMessage s;
        if (!decode<tf2_msgs::msg::TFMessage, tf2_msgs::msg::TFMessagePubSubType>(b, &s) ||
            s.transforms().size() != 1)
          problem = "does not decode to one transform";
        else if (s.transforms()[0].header().frame_id() != "map" ||
                 s.transforms()[0].child_frame_id() != "base_link" ||
                 !unit(s.transforms()[0].transform().rotation()))
          problem = "transform frames or rotation";
        else
          t = ns(s.transforms()[0].header().stamp());
        j = json(s);
      } else {
        diagnostic_msgs::msg::DiagnosticArray s;
        if (!decode<diagnostic_msgs::msg::DiagnosticArray,
                    diagnostic_msgs::msg::DiagnosticArrayPubSubType>(b, &s) ||
            s.status().empty())
          problem = "does not decode to statuses";
        t = last;  // wall-time rate: stamps may repeat
        j = json(s);
      }
      if (problem.empty() && o->file != "diagnostics" && t <= last)
        problem = "stamps not ascending at sample " + std::to_string(k);
      last = t;
      if (k == samples.size() / 2) {  // one from the middle of the run
        writeFile(out + "/" + o->file + ".cdr", std::string(b.begin(), b.end()));
        decoded = j;
      }
    }
    if (samples.empty()) problem = "nothing received";
    if (!decoded.empty()) writeFile(out + "/" + o->file + ".json", decoded + "\n");
    std::printf("probe: %s %s on %s: %zu samples%s%s\n", problem.empty() ? "OK  " : "FAIL",
                o->type.c_str(), o->topic.c_str(), samples.size(), problem.empty() ? "" : ": ",
                problem.c_str());
    ok = ok && problem.empty();
  }
  // The vehicle's counts of the hostile samples, from its last DiagnosticArray.
  {
    std::vector<std::vector<unsigned char>> d;
    {
      std::lock_guard<std::mutex> lock(outs[3]->captured.m);
      d = outs[3]->captured.samples;
    }
    std::map<std::string, std::map<std::string, std::string>> values;
    if (!d.empty()) {
      diagnostic_msgs::msg::DiagnosticArray a;
      if (decode<diagnostic_msgs::msg::DiagnosticArray,
                 diagnostic_msgs::msg::DiagnosticArrayPubSubType>(d.back(), &a))
        for (const auto& st : a.status())
          for (const auto& kv : st.values())
            values[st.name()][kv.key()] = kv.value();
    }
    const std::vector<std::pair<std::string, std::string>> expected = {
        {ns_name + "/imu", "rejected_zero_stamp"},
        {ns_name + "/imu", "rejected_malformed_stamp"},
        {ns_name + "/imu", "rejected_non_finite"},
        {ns_name + "/imu", "rejected_frame_id"},
        {ns_name + "/imu", "rejected_time_backwards"},
        {ns_name + "/imu", "rejected_bad_covariance"},
        {ns_name + "/mag", "rejected_frame_id"},
        {ns_name + "/mag", "rejected_non_finite"},
        {ns_name + "/gnss", "rejected_no_fix"},
        {ns_name + "/gnss", "rejected_zero_stamp"}};
    for (const auto& [who, key] : expected) {
      const std::string got = values[who].count(key) ? values[who][key] : "(none)";
      const bool held = got == "1";
      std::printf("probe: %s %s %s = %s (1 hostile sample sent)\n", held ? "OK  " : "FAIL",
                  who.c_str(), key.c_str(), got.c_str());
      ok = ok && held;
    }
  }
  for (auto& o : outs)
    sub->delete_datareader(o->reader);
  for (fdds::DomainParticipant* p : {dp, lp}) {
    p->delete_contained_entities();
    factory->delete_participant(p);
  }
  return ok ? 0 : 1;
}
