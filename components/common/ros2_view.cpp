#include "ros2_view.hpp"

#include "fusion/runtime/wire_schema.hpp"
#include "fusion/runtime/wire_types.hpp"
#include "nav_state.hpp"
#include "ros2_convert.hpp"

namespace fusion::components {

using runtime::WireTraits;

std::vector<Ros2View> ros2Views(const std::string& type) {
  if (type == WireTraits<msg::Imu>::name) return {{"", WireTraits<sensor_msgs::msg::Imu>::name}};
  if (type == WireTraits<msg::MagneticField>::name)
    return {{"", WireTraits<sensor_msgs::msg::MagneticField>::name}};
  if (type == WireTraits<msg::GnssFix>::name)
    return {{"", WireTraits<sensor_msgs::msg::NavSatFix>::name},
            {"/velocity", WireTraits<geometry_msgs::msg::TwistWithCovarianceStamped>::name}};
  if (type == WireTraits<msg::NavState>::name)
    return {{"", WireTraits<sensor_msgs::msg::NavSatFix>::name}};
  return {};
}

std::vector<std::string> ros2ViewBytes(const std::string& type, const void* m) {
  std::vector<std::string> out;
  if (type == WireTraits<msg::Imu>::name) {
    sensor_msgs::msg::Imu r;
    ros2::toRos(*static_cast<const msg::Imu*>(m), "imu_link", &r);
    out.push_back(runtime::serializeSample(WireTraits<sensor_msgs::msg::Imu>::name, &r));
  } else if (type == WireTraits<msg::MagneticField>::name) {
    sensor_msgs::msg::MagneticField r;
    ros2::toRos(*static_cast<const msg::MagneticField*>(m), "imu_link", &r);
    out.push_back(runtime::serializeSample(WireTraits<sensor_msgs::msg::MagneticField>::name, &r));
  } else if (type == WireTraits<msg::GnssFix>::name) {
    const auto& s = *static_cast<const msg::GnssFix*>(m);
    sensor_msgs::msg::NavSatFix r;
    ros2::toRos(s, "gps", &r);
    out.push_back(runtime::serializeSample(WireTraits<sensor_msgs::msg::NavSatFix>::name, &r));
    geometry_msgs::msg::TwistWithCovarianceStamped v;
    out.push_back(ros2::velocityToRos(s, "gps", &v)
                      ? runtime::serializeSample(
                            WireTraits<geometry_msgs::msg::TwistWithCovarianceStamped>::name, &v)
                      : std::string());
  } else if (type == WireTraits<msg::NavState>::name) {
    const auto& s = *static_cast<const msg::NavState*>(m);
    NavEstimate e;
    if (s.status() == 0 && readNavState(s, &e)) {
      sensor_msgs::msg::NavSatFix r;
      ros2::navSatFix(e.t_ns, e.s.pos, e.P.block<3, 3>(0, 0), "base_link", &r);
      r.latitude(s.lat_deg());  // the estimate's own degrees, not their round trip in radians
      r.longitude(s.lon_deg());
      r.altitude(s.alt_m());
      out.push_back(runtime::serializeSample(WireTraits<sensor_msgs::msg::NavSatFix>::name, &r));
    } else {
      out.push_back(std::string());
    }
  }
  return out;
}

}  // namespace fusion::components
