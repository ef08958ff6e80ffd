#include <cmath>
#include <functional>
#include <map>
#include <sstream>

#include "fusion/runtime/participant.hpp"
#include "fusion/runtime/wire_types.hpp"
#include "fusion_msgsPubSubTypes.h"
#include "ros2_msgsPubSubTypes.h"
#include "wire_print_ros2.hpp"
#include "wire_support.hpp"

namespace fusion::runtime {
namespace {

using fdds_type = eprosima::fastdds::dds::TopicDataType;

struct Entry {
  std::function<fdds_type*()> make;
  std::function<std::shared_ptr<void>()> sample;
  SampleCopier copy;
  std::function<std::string(const void*)> print;
  HeaderAccessor header;
};

std::ostream& operator<<(std::ostream& os, const msg::Vector3& v) {
  return os << '(' << v.x() << ", " << v.y() << ", " << v.z() << ')';
}

std::string head(const msg::Header& h) {
  std::ostringstream os;
  os << "t=" << h.stamp_ns() << " seq=" << h.seq() << " src=" << h.source();
  if (!h.frame_id().empty()) os << " frame=" << h.frame_id();
  return os.str();
}

template <std::size_t N>
std::string diag(const std::array<double, N>& m) {
  std::ostringstream os;
  os << '[' << m[0] << ", " << m[4] << ", " << m[8] << ']';
  return os.str();
}

std::string print(const msg::Imu& m) {
  std::ostringstream os;
  os.precision(9);
  os << head(m.header()) << " gyro_radps=" << m.angular_rate_radps()
     << " accel_mps2=" << m.specific_force_mps2()
     << " var_gyro=" << diag(m.angular_rate_covariance())
     << " var_accel=" << diag(m.specific_force_covariance());
  if (!std::isnan(m.temperature_c())) os << " temp_c=" << m.temperature_c();
  return os.str();
}
std::string print(const msg::MagneticField& m) {
  std::ostringstream os;
  os.precision(9);
  os << head(m.header()) << " field_uT=" << m.field_uT() << " var=" << diag(m.covariance());
  return os.str();
}
std::string print(const msg::GnssFix& m) {
  std::ostringstream os;
  os.precision(12);
  os << head(m.header()) << " lat=" << m.lat_deg() << " lon=" << m.lon_deg()
     << " alt_m=" << m.alt_m() << " vel_ned=" << m.velocity_ned_mps()
     << " var_pos=" << diag(m.position_covariance_ned()) << " fix=" << int(m.fix_type())
     << " sats=" << int(m.num_sats());
  return os.str();
}
std::string print(const msg::GnssRaw& m) {
  std::ostringstream os;
  os.precision(12);
  os << head(m.header()) << " week=" << m.gps_week() << " tow_s=" << m.gps_tow_s()
     << " sats=" << m.satellites().size();
  os.precision(6);
  for (const auto& s : m.satellites())
    os << ' ' << s.system() << (s.prn() < 10 ? "0" : "") << int(s.prn())
       << (s.used_in_fix() ? "" : "(unused)") << " el=" << s.elevation_deg();
  return os.str();
}
std::string print(const msg::RawSensorSample& m) {
  std::ostringstream os;
  os << head(m.header()) << " dl=[";
  for (std::size_t i = 0; i < m.digital_levels().size(); ++i)
    os << (i ? ", " : "") << m.digital_levels()[i];
  os << ']';
  if (!std::isnan(m.temperature_c())) os << " temp_c=" << m.temperature_c();
  return os.str();
}
std::string print(const msg::SyncedSample& m) {
  std::ostringstream os;
  os << "stream=" << m.stream() << " origin=" << m.origin() << '#' << m.origin_seq()
     << (m.interpolated() ? " interpolated" : "") << " | ";
  if (!m.imu().empty()) os << print(m.imu()[0]);
  if (!m.mag().empty()) os << print(m.mag()[0]);
  if (!m.gnss().empty()) os << print(m.gnss()[0]);
  if (!m.gnss_raw().empty()) os << print(m.gnss_raw()[0]);
  return os.str();
}
// A batch: its header and size on the first line, then one line per sample.
std::string print(const msg::SyncedBatch& m) {
  std::ostringstream os;
  os << head(m.header()) << " samples=" << m.samples().size();
  for (const auto& s : m.samples())
    os << "\n  " << print(s);
  return os.str();
}
std::string print(const msg::NavState& m) {
  std::ostringstream os;
  os.precision(12);
  os << head(m.header()) << " est=" << m.estimator_id() << " resets=" << m.reset_counter()
     << " lat=" << m.lat_deg() << " lon=" << m.lon_deg() << " alt_m=" << m.alt_m()
     << " vel_ned=" << m.velocity_ned_mps() << " q_nb=(" << m.q_nb().w() << ", " << m.q_nb().x()
     << ", " << m.q_nb().y() << ", " << m.q_nb().z() << ") dim=" << m.state_dim();
  const auto n = m.state_dim();
  if (m.covariance().size() == static_cast<std::size_t>(n) * n && n >= 3)
    os << " std_pos_m=(" << std::sqrt(m.covariance()[0]) << ", " << std::sqrt(m.covariance()[n + 1])
       << ", " << std::sqrt(m.covariance()[2 * n + 2]) << ')';
  return os.str();
}
std::string print(const msg::Heading& m) {
  std::ostringstream os;
  os.precision(9);
  os << head(m.header()) << " heading_rad=" << m.heading_rad()
     << " std_rad=" << std::sqrt(m.heading_variance_rad2()) << " roll_rad=" << m.roll_rad()
     << " pitch_rad=" << m.pitch_rad();
  return os.str();
}
std::string print(const msg::FilterHealth& m) {
  std::ostringstream os;
  os << head(m.header()) << " instance=" << m.instance() << " status=" << int(m.status())
     << " nis=" << m.nis() << " dof=" << m.nis_dof() << " accepted=" << m.accepted()
     << " rejected=" << m.rejected() << " isolated=" << m.isolated();
  if (!m.detail().empty()) os << " detail=\"" << m.detail() << '"';
  return os.str();
}
std::string print(const msg::FusionCommand& m) {
  std::ostringstream os;
  os << head(m.header()) << " target=" << m.target() << " mode=" << int(m.mode())
     << " beta=" << m.beta() << " resets=" << m.reset_counter() << " dim=" << m.state_dim();
  return os.str();
}
std::string print(const msg::Heartbeat& m) {
  std::ostringstream os;
  os << head(m.header()) << " instance=" << m.instance() << " type=" << m.component_type()
     << " status=" << int(m.status());
  if (!m.message().empty()) os << " message=\"" << m.message() << '"';
  for (std::size_t i = 0; i < m.counter_names().size() && i < m.counter_values().size(); ++i)
    os << ' ' << m.counter_names()[i] << '=' << m.counter_values()[i];
  return os.str();
}

// A sample that does not decode (a malformed or hostile payload) must not take its reader's
// process down: the generated deserialize() lets some of fastcdr's exceptions escape (a bad
// encapsulation byte throws BadParamException, found by tests/fuzz/fuzz_wire), and Fast DDS 2.9
// neither catches them nor looks at deserialize()'s result. So every exception ends here, and
// the reader that is taking the sample on this thread is told to drop it (takeUndecodable).
thread_local bool t_undecodable = false;

template <class PubSub>
struct GuardedType : PubSub {
  bool deserialize(eprosima::fastrtps::rtps::SerializedPayload_t* payload, void* data) override {
    bool ok = false;
    try {
      ok = PubSub::deserialize(payload, data);
    } catch (...) {
      ok = false;
    }
    if (!ok) t_undecodable = true;
    return ok;
  }
};

using ::fusion::runtime::print;  // the ROS 2 messages' (wire_print_ros2.cpp)

// What the runtime reads of a header: the project's (stamp_ns, source) or ROS 2's (stamp).
HeaderView view(const msg::Header& h) {
  return {h.stamp_ns(), &h.source()};
}
HeaderView view(const std_msgs::msg::Header& h) {
  return {rosStampNs(h.stamp()), nullptr};
}
template <class T>
HeaderView headerOf(const T& m) {
  return view(m.header());
}
template <>
HeaderView headerOf(const rmw_dds_common::msg::ParticipantEntitiesInfo&) {
  return {0, nullptr};
}
template <>
HeaderView headerOf(const tf2_msgs::msg::TFMessage& m) {
  return m.transforms().empty() ? HeaderView{0, nullptr} : view(m.transforms()[0].header());
}

template <class T>
std::shared_ptr<void> copyOf(const void* p) {
  return std::make_shared<T>(*static_cast<const T*>(p));
}

template <class T, class PubSub>
Entry entry() {
  return Entry{
      [] { return new GuardedType<PubSub>(); },
      [] { return std::shared_ptr<void>(new T(), [](void* p) { delete static_cast<T*>(p); }); },
      &copyOf<T>, [](const void* p) { return print(*static_cast<const T*>(p)); },
      [](const void* p) { return headerOf(*static_cast<const T*>(p)); }};
}
template <class T, class PubSub>
std::pair<const std::string, Entry> ros2() {
  return {WireTraits<T>::name, entry<T, PubSub>()};
}

const std::map<std::string, Entry>& table() {
  static const std::map<std::string, Entry> t = {
      {WireTraits<msg::Imu>::name, entry<msg::Imu, msg::ImuPubSubType>()},
      {WireTraits<msg::MagneticField>::name,
       entry<msg::MagneticField, msg::MagneticFieldPubSubType>()},
      {WireTraits<msg::GnssFix>::name, entry<msg::GnssFix, msg::GnssFixPubSubType>()},
      {WireTraits<msg::GnssRaw>::name, entry<msg::GnssRaw, msg::GnssRawPubSubType>()},
      {WireTraits<msg::RawSensorSample>::name,
       entry<msg::RawSensorSample, msg::RawSensorSamplePubSubType>()},
      {WireTraits<msg::SyncedBatch>::name, entry<msg::SyncedBatch, msg::SyncedBatchPubSubType>()},
      {WireTraits<msg::NavState>::name, entry<msg::NavState, msg::NavStatePubSubType>()},
      {WireTraits<msg::Heading>::name, entry<msg::Heading, msg::HeadingPubSubType>()},
      {WireTraits<msg::FilterHealth>::name,
       entry<msg::FilterHealth, msg::FilterHealthPubSubType>()},
      {WireTraits<msg::FusionCommand>::name,
       entry<msg::FusionCommand, msg::FusionCommandPubSubType>()},
      {WireTraits<msg::Heartbeat>::name, entry<msg::Heartbeat, msg::HeartbeatPubSubType>()},
      ros2<sensor_msgs::msg::Imu, sensor_msgs::msg::ImuPubSubType>(),
      ros2<sensor_msgs::msg::MagneticField, sensor_msgs::msg::MagneticFieldPubSubType>(),
      ros2<sensor_msgs::msg::NavSatFix, sensor_msgs::msg::NavSatFixPubSubType>(),
      ros2<geometry_msgs::msg::TwistWithCovarianceStamped,
           geometry_msgs::msg::TwistWithCovarianceStampedPubSubType>(),
      ros2<geometry_msgs::msg::PoseWithCovarianceStamped,
           geometry_msgs::msg::PoseWithCovarianceStampedPubSubType>(),
      ros2<geometry_msgs::msg::PoseStamped, geometry_msgs::msg::PoseStampedPubSubType>(),
      ros2<geometry_msgs::msg::TwistStamped, geometry_msgs::msg::TwistStampedPubSubType>(),
      ros2<geometry_msgs::msg::Vector3Stamped, geometry_msgs::msg::Vector3StampedPubSubType>(),
      ros2<geometry_msgs::msg::PointStamped, geometry_msgs::msg::PointStampedPubSubType>(),
      ros2<geometry_msgs::msg::QuaternionStamped,
           geometry_msgs::msg::QuaternionStampedPubSubType>(),
      ros2<geometry_msgs::msg::TransformStamped, geometry_msgs::msg::TransformStampedPubSubType>(),
      ros2<nav_msgs::msg::Odometry, nav_msgs::msg::OdometryPubSubType>(),
      ros2<tf2_msgs::msg::TFMessage, tf2_msgs::msg::TFMessagePubSubType>(),
      ros2<diagnostic_msgs::msg::DiagnosticArray,
           diagnostic_msgs::msg::DiagnosticArrayPubSubType>(),
      ros2<rmw_dds_common::msg::ParticipantEntitiesInfo,
           rmw_dds_common::msg::ParticipantEntitiesInfoPubSubType>(),
  };
  return t;
}

const Entry& find(const std::string& name) {
  auto it = table().find(name);
  if (it == table().end()) throw DdsError("unknown wire type '" + name + "'");
  return it->second;
}

}  // namespace

const std::vector<std::string>& wireTypeNames() {
  static const std::vector<std::string> names = [] {
    std::vector<std::string> n;
    for (const auto& [k, v] : table())
      n.push_back(k);
    return n;
  }();
  return names;
}

bool isWireType(const std::string& name) {
  return table().count(name) > 0;
}

bool isRos2Type(const std::string& name) {
  return name.find("::msg::dds_::") != std::string::npos;
}

int64_t rosStampNs(const builtin_interfaces::msg::Time& t) {
  // sec is int32: every value times 1e9 fits in int64; nanosec beyond 1e9 is not a valid time.
  return static_cast<int64_t>(t.sec()) * 1'000'000'000 + static_cast<int64_t>(t.nanosec());
}

builtin_interfaces::msg::Time rosTime(int64_t ns) {
  constexpr int64_t kNs = 1'000'000'000;
  builtin_interfaces::msg::Time t;
  int64_t sec = ns / kNs, rem = ns % kNs;
  if (rem < 0) {
    rem += kNs;
    --sec;
  }
  if (sec > INT32_MAX) {
    sec = INT32_MAX;
    rem = kNs - 1;
  } else if (sec < INT32_MIN) {
    sec = INT32_MIN;
    rem = 0;
  }
  t.sec(static_cast<int32_t>(sec));
  t.nanosec(static_cast<uint32_t>(rem));
  return t;
}

std::string formatSample(const std::string& type_name, const void* data) {
  return find(type_name).print(data);
}

HeaderAccessor headerAccessor(const std::string& type_name) {
  return find(type_name).header;
}

eprosima::fastdds::dds::TopicDataType* makeTypeSupport(const std::string& type_name) {
  return find(type_name).make();
}

std::shared_ptr<void> makeSample(const std::string& type_name) {
  return find(type_name).sample();
}

SampleCopier sampleCopier(const std::string& type_name) {
  return find(type_name).copy;
}

bool takeUndecodable() {
  const bool u = t_undecodable;
  t_undecodable = false;
  return u;
}

}  // namespace fusion::runtime
