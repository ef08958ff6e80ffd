// The gnss driver's sources ros2 and mcap: sensor_msgs/NavSatFix with its velocity from a
// TwistWithCovarianceStamped topic, live or from an MCAP file, or a run.mcap's GnssFix.
#include "gnss_driver_class.hpp"

namespace fusion::components::gnss_driver {

void GnssDriver::configureRos() {
  const std::string topic = rosTopic();
  vel_tolerance_ns_ = std::llround(params().getDouble("velocity_tolerance_s") * 1e9);
  with_velocity_ = !params().getString("velocity_topic").empty();
  subscribeTopic<sensor_msgs::msg::NavSatFix>(
      topic, rosQos(),
      [this, topic](const sensor_msgs::msg::NavSatFix& m) { fixFromRos(topic, m); });
  if (!with_velocity_) return;
  const std::string vtopic = rosTopic("velocity_topic");
  subscribeTopic<geometry_msgs::msg::TwistWithCovarianceStamped>(
      vtopic, rosQos(), [this, vtopic](const geometry_msgs::msg::TwistWithCovarianceStamped& m) {
        velocityFromRos(vtopic, m);
      });
}

void GnssDriver::configureMcap() {
  const auto& p = params();
  vel_tolerance_ns_ = std::llround(p.getDouble("velocity_tolerance_s") * 1e9);
  with_velocity_ = !p.getString("velocity_topic").empty();
  // A NavSatFix's altitude is ellipsoidal and its velocity ENU by definition, a GnssFix's as
  // the project defines them: the table's datum and conventions do not apply.
  rows_.alt_offset_m = 0;
  rows_.velocity_up = false;
  rows_.rtklib_quality = false;
  auto src = openMcap(mcapWants(p));
  if (src->typeOf(0) == runtime::WireTraits<msg::GnssFix>::name) {
    if (with_velocity_)
      throw estimation::ConfigError(name() + ".parameters.velocity_topic",
                                    p.getString("topic") +
                                        " is fusion/msg/GnssFix, which has its velocity: "
                                        "leave velocity_topic empty",
                                    p.getString("velocity_topic"));
    table_ = mcapRows(std::move(src), fields(), nativeColumns());
  } else {
    mcap_ = std::move(src);
  }
}

bool GnssDriver::produceMcap(int64_t* available_ns) {
  using Twist = geometry_msgs::msg::TwistWithCovarianceStamped;
  for (;;) {
    while (ready_.empty()) {
      McapTopics::Message m;
      if (!mcap_->next(&m)) {
        if (pending_) publishRosFix();  // the last fix: its velocity never came
        if (ready_.empty()) return false;
        break;
      }
      const std::string where = mcap_->where(m);
      if (!m.sample) {
        reject("undecodable", where + ": does not decode as " + *m.type);
        continue;
      }
      if (m.want == 0)
        fixFromRos(where, *static_cast<const sensor_msgs::msg::NavSatFix*>(m.sample));
      else
        velocityFromRos(where, *static_cast<const Twist*>(m.sample));
    }
    prepared_ = ready_.front();
    ready_.pop_front();
    if (droppedByOutage(prepared_.t_ns)) continue;
    *available_ns = prepared_.t_ns;
    return true;
  }
}

bool GnssDriver::rosCovariance(const std::array<double, 9>& c, bool diagonal_only,
                               const Eigen::Vector3d& fallback, Eigen::Matrix3d* P) {
  const auto k = ros2::covarianceKind(c);
  if (k == ros2::CovarianceKind::kMalformed) return false;
  if (k != ros2::CovarianceKind::kProvided) {
    *P = fallback.cwiseAbs2().asDiagonal();
    return true;
  }
  std::array<double, 9> d = c;
  if (diagonal_only)
    for (int i = 0; i < 9; ++i)
      if (i % 4 != 0) d[static_cast<std::size_t>(i)] = 0;
  *P = ros2::covarianceFromRos(d, nav::ros::enuFromNed());
  return true;
}

void GnssDriver::fixFromRos(const std::string& topic, const sensor_msgs::msg::NavSatFix& m) {
  int64_t t = 0;
  if (!rosSampleTime(m.header(), topic, &t)) return;
  if (m.status().status() < 0) {
    reject("no_fix", topic + ": status NO_FIX");
    return;
  }
  if (!std::isfinite(m.latitude()) || !std::isfinite(m.longitude()) ||
      !std::isfinite(m.altitude()) || std::abs(m.latitude()) > 90 ||
      std::abs(m.longitude()) > 180) {
    reject("non_finite", topic + ": latitude, longitude or altitude not finite or out of range");
    return;
  }
  Fix f;
  // position_covariance_type: 0 unknown, 1 approximated, 2 diagonal known, 3 known.
  if (!rosCovariance(m.position_covariance(), m.position_covariance_type() == 2, rows_.pos_std_m,
                     &f.pos_cov)) {
    reject("bad_covariance", topic +
                                 ": position_covariance with a non-finite element or a "
                                 "negative variance");
    return;
  }
  if (m.position_covariance_type() == 0) f.pos_cov = rows_.pos_std_m.cwiseAbs2().asDiagonal();
  f.t_ns = t;
  f.lat_deg = m.latitude();
  f.lon_deg = m.longitude();
  f.alt_m = m.altitude() + rows_.alt_offset_m;
  f.vel_ned_mps = Eigen::Vector3d::Constant(NAN);
  f.vel_cov = rows_.vel_std_mps.cwiseAbs2().asDiagonal();
  f.fix_type = m.status().status() == 2 ? 2 : 1;  // GBAS (RTK, float or fixed) or single/SBAS
  f.num_sats = 0;                                 // NavSatFix does not say
  rosAccepted(t);
  if (pending_) publishRosFix();  // its velocity never came
  fix_ = f;
  pending_ = true;
  if (!with_velocity_ || (have_vel_ && std::abs(vel_t_ - t) <= vel_tolerance_ns_)) {
    if (with_velocity_) attachVelocity();
    publishRosFix();
  }
}

void GnssDriver::velocityFromRos(const std::string& topic,
                                 const geometry_msgs::msg::TwistWithCovarianceStamped& m) {
  std::string why;
  const std::string reason = ros2::checkHeader(m.header(), "", &why);
  if (!reason.empty()) {
    reject("velocity_" + reason, topic + ": " + why);
    return;
  }
  if (!ros2::finite(m.twist().twist().linear())) {
    reject("velocity_non_finite", topic + ": linear velocity not finite");
    return;
  }
  std::array<double, 9> c{};
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j)
      c[static_cast<std::size_t>(3 * i + j)] =
          m.twist().covariance()[static_cast<std::size_t>(6 * i + j)];
  Eigen::Matrix3d P;
  if (!rosCovariance(c, false, rows_.vel_std_mps, &P)) {
    reject("velocity_bad_covariance", topic +
                                          ": covariance with a non-finite element or a "
                                          "negative variance");
    return;
  }
  vel_t_ = rosTimeNs(m.header().stamp());
  vel_ned_ = nav::ros::enuFromNed() * vec(m.twist().twist().linear());
  vel_cov_ = P;
  have_vel_ = true;
  if (!pending_) return;
  if (std::abs(vel_t_ - fix_.t_ns) <= vel_tolerance_ns_) {
    attachVelocity();
    publishRosFix();
  } else if (vel_t_ > fix_.t_ns) {
    publishRosFix();  // a later velocity: this fix's never came
  }
}

void GnssDriver::attachVelocity() {
  fix_.vel_ned_mps = vel_ned_;
  fix_.vel_cov = vel_cov_;
}

void GnssDriver::publishRosFix() {
  pending_ = false;
  if (mcap_) {
    ready_.push_back(fix_);
    return;
  }
  fillFix(msg_, fix_);
  out_.publish(msg_);
}

}  // namespace fusion::components::gnss_driver
