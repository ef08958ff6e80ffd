// magnetometer: the magnetometer driver. Sources: sim (a scenario's magnetometer), replay (a
// sensor-log folder's mag.csv or any CSV with a column mapping) or ros2 (sensor_msgs/
// MagneticField from a ROS 2 driver: tesla, FLU -> uT, FRD) or mcap (a topic of an MCAP file:
// sensor_msgs/MagneticField as from ROS 2, or a run.mcap's fusion/msg/MagneticField read as its
// mag.csv would be). Hard- and soft-iron correction
// (the triad calibration block: m = S m~ - b), the mounting rotation, and the covariance.
#include <cmath>

#include "../common/driver.hpp"
#include "../common/ros2_convert.hpp"
#include "../common/wire_eigen.hpp"
#include "fusion/scenario/scenario.hpp"

namespace fusion::components {
namespace {

using runtime::ComponentSpec;
using runtime::Direction;
using runtime::QosRole;

const std::vector<std::string> kFields = {"mag_x", "mag_y", "mag_z"};
// The sensor-log column of each field (mag.csv; a run.mcap's fusion/msg/MagneticField).
const std::map<std::string, std::string> kNative = {
    {"mag_x", "mag_x_uT"}, {"mag_y", "mag_y_uT"}, {"mag_z", "mag_z_uT"}};

class MagDriver : public PublishingDriver<msg::MagneticField> {
 public:
  static ComponentSpec describe() {
    ComponentSpec s;
    s.summary =
        "magnetometer driver: simulated, replayed or ROS 2 field -> calibrated body-frame field";
    s.params = commonParams("mag", {"sim", "replay", "ros2", "mcap"}, kFields);
    s.check = [](const runtime::LaunchConfig& cfg, const std::string& instance) {
      auto problems = checkSource(cfg, instance);
      if (problems.empty())
        problems = checkMcap(cfg, instance, mcapWants(cfg.components.at(instance).params));
      return problems;
    };
    s.subscribes_by_name = driverSubscriptions;
    for (auto& p : TriadCalibrationBlock::params("iron", "uT", "hard iron (bias) / soft iron (S)"))
      s.params.push_back(p);
    s.params.push_back(ParamSpec::Double("noise_std_uT", 0.1)
                           .range(1e-6, 1e3)
                           .withUnit("uT")
                           .doc("per-sample standard deviation for the covariance"));
    s.params.push_back(ParamSpec::Double("max_field_uT", 10000)
                           .range(1e-3, 1e9)
                           .withUnit("uT")
                           .doc("replay: a row with a field beyond this on any axis is rejected "
                                "(implausible; the Earth's is below 70 uT)"));
    s.params.push_back(ParamSpec::Bool("skip_repeated", false)
                           .doc("drop a sample equal to the previous one (a slower sensor sampled "
                                "in a faster log)"));
    s.topics = {{"out", Direction::kPublish, runtime::WireTraits<msg::MagneticField>::name, "mag",
                 QosRole::kSensor, "calibrated magnetic field in the body frame"}};
    return s;
  }

  void configure() override {
    configureCommon("mag");
    const auto& p = params();
    out_ = advertise<msg::MagneticField>("out");
    iron_.configure(p, "iron", "uT", 1.0);
    max_field_ = p.getDouble("max_field_uT");
    var_ = std::pow(p.getDouble("noise_std_uT"), 2);
    skip_repeated_ = p.getBool("skip_repeated");
    const auto& units = p.getMap("units");
    const double fm = unitFactor("mag", units.count("mag") ? units.at("mag") : "uT");
    if (live()) {
      const std::string topic = rosTopic();
      subscribeTopic<sensor_msgs::msg::MagneticField>(
          topic, rosQos(), [this, topic](const sensor_msgs::msg::MagneticField& m) {
            if (fromRos(topic, m)) publishPrepared();
          });
    } else if (source() == "mcap") {
      auto src = openMcap(mcapWants(p));
      if (src->typeOf(0) == runtime::WireTraits<msg::MagneticField>::name)
        table_ = mcapRows(std::move(src), kFields, kNative);
      else
        mcap_ = std::move(src);
    } else if (source() == "sim") {
      const scenario::Scenario sc = scenario::loadScenarioFile(p.getString("scenario"));
      sim_.emplace(sc.trajectory, sc.mag);
      length_ns_ = sim::Trajectory(sc.trajectory).durationNs();
      logFaults(sim_->faults());
    } else {
      table_ =
          openTable("mag.csv", kFields, kNative, {{"mag_x", fm}, {"mag_y", fm}, {"mag_z", fm}}, {});
    }
  }

 private:
  // Source mcap: the topic, as the ROS 2 message or the project's own.
  static std::vector<McapTopics::Want> mcapWants(const runtime::Params& p) {
    using runtime::WireTraits;
    return {
        {p.getString("topic"),
         {WireTraits<msg::MagneticField>::name, WireTraits<sensor_msgs::msg::MagneticField>::name},
         "topic"}};
  }
  // Source ros2 (on the strand) and mcap (on the streaming thread): sensor_msgs/MagneticField
  // (T, FLU) -> calibrated uT, FRD, prepared for publishPrepared(); false when rejected.
  bool fromRos(const std::string& topic, const sensor_msgs::msg::MagneticField& in) {
    int64_t t = 0;
    if (!rosSampleTime(in.header(), topic, &t)) return false;
    if (!ros2::finite(in.magnetic_field())) {
      reject("non_finite", topic + ": magnetic_field is not finite");
      return false;
    }
    const auto k = ros2::covarianceKind(in.magnetic_field_covariance());
    if (k == ros2::CovarianceKind::kMalformed) {
      reject("bad_covariance",
             topic + ": a covariance with a non-finite element or a negative variance");
      return false;
    }
    const Eigen::Vector3d m = nav::ros::fluFromFrd() * vec(in.magnetic_field()) * 1e6;
    if (m.cwiseAbs().maxCoeff() > max_field_) {
      reject("implausible", topic + ": field beyond max_field_uT");
      return false;
    }
    rosAccepted(t);
    ros_sample_ = true;
    t_ns_ = t;
    field_b_ = mounting() * iron_.apply(m, NAN);
    ros_cov_ = Eigen::Matrix3d::Identity() * var_;  // unknown (zeros) or not provided: the model
    if (k == ros2::CovarianceKind::kProvided)
      ros_cov_ = nav::ros::rotateCovariance<3>(
          mounting(),
          ros2::covarianceFromRos(in.magnetic_field_covariance(), nav::ros::fluFromFrd()) * 1e12);
    return true;
  }

  bool produce(int64_t* available_ns) override {
    if (mcap_) {  // sensor_msgs/MagneticField messages of an MCAP file, as from ROS 2
      McapTopics::Message msg;
      for (;;) {
        if (!mcap_->next(&msg)) return false;
        if (!msg.sample) {
          reject("undecodable",
                 mcap_->where(msg) + ": does not decode as sensor_msgs/msg/MagneticField");
          continue;
        }
        if (fromRos(mcap_->where(msg),
                    *static_cast<const sensor_msgs::msg::MagneticField*>(msg.sample)))
          break;
      }
      *available_ns = t_ns_;
      return true;
    }
    ros_sample_ = false;
    Eigen::Vector3d m;
    for (;;) {
      if (sim_) {
        sim::MagSample s;
        if (!sim_->next(s)) return false;
        t_ns_ = s.t_ns;
        m = s.field_uT;
        break;
      }
      if (!nextRow(*table_, t_ns_, row_)) return false;
      m = Eigen::Vector3d(row_[0], row_[1], row_[2]);
      if (!m.allFinite()) {
        reject("non_finite", table_->where() + ": field not finite");
        continue;
      }
      if (m.cwiseAbs().maxCoeff() > max_field_) {
        reject("implausible", table_->where() + ": field beyond max_field_uT");
        continue;
      }
      if (skip_repeated_ && have_prev_ && m == prev_raw_) {
        ++repeated_;
        continue;
      }
      break;
    }
    prev_raw_ = m;
    have_prev_ = true;
    field_b_ = mounting() * iron_.apply(m, NAN);
    *available_ns = t_ns_;
    return true;
  }
  void publishPrepared() override {
    msg_.header().stamp_ns(t_ns_);
    msg_.header().frame_id("body");
    msg_.field_uT().x(field_b_.x());
    msg_.field_uT().y(field_b_.y());
    msg_.field_uT().z(field_b_.z());
    std::array<double, 9> c{};
    c[0] = c[4] = c[8] = var_;
    if (ros_sample_)
      for (int i = 0; i < 9; ++i)
        c[static_cast<std::size_t>(i)] = ros_cov_(i / 3, i % 3);
    msg_.covariance(c);
    out_.publish(msg_);
  }
  msg::MagneticField msg_;
  TriadCalibrationBlock iron_;
  double var_ = 0;
  bool skip_repeated_ = false, have_prev_ = false;
  double max_field_ = 10000;
  int64_t repeated_ = 0;
  Eigen::Vector3d prev_raw_, field_b_;
  Eigen::Matrix3d ros_cov_ = Eigen::Matrix3d::Zero();
  std::optional<sim::MagSim> sim_;
  std::unique_ptr<sensorlog::RowSource> table_;
  std::unique_ptr<McapTopics> mcap_;  // source mcap with sensor_msgs/MagneticField
  bool ros_sample_ = false;           // the prepared sample is a ROS 2 message (its covariance)
  std::vector<double> row_;
  int64_t t_ns_ = 0;
};

}  // namespace
}  // namespace fusion::components

using fusion::components::MagDriver;
FUSION_REGISTER_COMPONENT("magnetometer", MagDriver)
