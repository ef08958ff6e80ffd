// imu: the IMU driver. Sources: sim (a scenario's IMU), replay (a sensor-log folder's imu.csv or
// any CSV with a column mapping), raw (digital levels through the seed's ADC conversion), ros2
// (sensor_msgs/Imu from a ROS 2 driver: FLU -> FRD, its covariances or this driver's model) or
// mcap (a topic of an MCAP file: sensor_msgs/Imu taken as from ROS 2, or the project's own
// fusion/msg/Imu of a run.mcap read as its imu.csv would be; paced like a replay).
// Every sample then goes through the calibration block (w = S w~ - beta - a_T dT, in the sensor
// frame) and the mounting rotation into the body frame, and is published with its covariance.
#include <cmath>

#include "../common/driver.hpp"
#include "../common/ros2_convert.hpp"
#include "../common/wire_eigen.hpp"
#include "fusion/estimation/status.hpp"
#include "fusion/scenario/scenario.hpp"

namespace fusion::components {
namespace {

using runtime::ComponentSpec;
using runtime::Direction;
using runtime::QosRole;

const std::vector<std::string> kFields = {"gyro_x",  "gyro_y",  "gyro_z",     "accel_x",
                                          "accel_y", "accel_z", "temperature"};
// The sensor-log column of each field (imu.csv; a run.mcap's fusion/msg/Imu in the same form).
const std::map<std::string, std::string> kNative = {
    {"gyro_x", "gyro_x_radps"},      {"gyro_y", "gyro_y_radps"},  {"gyro_z", "gyro_z_radps"},
    {"accel_x", "accel_x_mps2"},     {"accel_y", "accel_y_mps2"}, {"accel_z", "accel_z_mps2"},
    {"temperature", "temperature_c"}};
const std::vector<std::string> kRawFields = {"dl_0", "dl_1", "dl_2",       "dl_3",
                                             "dl_4", "dl_5", "temperature"};

class ImuDriver : public PublishingDriver<msg::Imu> {
 public:
  static ComponentSpec describe() {
    ComponentSpec s;
    s.summary =
        "IMU driver: simulated, replayed, raw or ROS 2 samples -> calibrated body-frame Imu";
    std::vector<std::string> keys = kFields;
    keys.insert(keys.end(), kRawFields.begin(), kRawFields.end() - 1);
    s.params = commonParams("imu", {"sim", "replay", "raw", "ros2", "mcap"}, keys);
    s.check = [](const runtime::LaunchConfig& cfg, const std::string& instance) {
      auto problems = checkSource(cfg, instance);
      if (problems.empty())
        problems = checkMcap(cfg, instance, mcapWants(cfg.components.at(instance).params));
      return problems;
    };
    s.subscribes_by_name = driverSubscriptions;
    for (auto& p : TriadCalibrationBlock::params("gyro", "dps", "gyro"))
      s.params.push_back(p);
    for (auto& p : TriadCalibrationBlock::params("accel", "mps2", "accelerometer"))
      s.params.push_back(p);
    auto more = std::vector<ParamSpec>{
        ParamSpec::Double("gyro_noise_density_dps_rthz", 0.005)
            .range(0, 100)
            .withUnit("deg/s/sqrt(Hz)")
            .doc("white noise density for the published covariance"),
        ParamSpec::Double("accel_noise_density_mps2_rthz", 0.0005)
            .range(0, 100)
            .withUnit("m/s^2/sqrt(Hz)")
            .doc("white noise density for the published covariance"),
        ParamSpec::Double("nominal_rate_hz", 100)
            .range(0.1, 100000)
            .withUnit("Hz")
            .doc("sample rate for the covariance (variance = density^2 * rate)"),
        ParamSpec::Double("max_rate_radps", 100)
            .range(1e-3, 1e9)
            .withUnit("rad/s")
            .doc("replay: a row with an angular rate beyond this on any axis is rejected "
                 "(implausible; 100 rad/s is 5700 deg/s, above any MEMS full scale)"),
        ParamSpec::Double("max_specific_force_mps2", 2000)
            .range(1e-3, 1e9)
            .withUnit("m/s^2")
            .doc("replay: a row with a specific force beyond this on any axis is rejected "
                 "(implausible; 2000 m/s^2 is 200 g)"),
        ParamSpec::Int("adc_bits", 16).range(1, 32).doc("raw: converter resolution n"),
        ParamSpec::Double("adc_vref_v", 5.0)
            .range(1e-6, 1e3)
            .withUnit("V")
            .doc("raw: reference voltage V_ref (LSB = V_ref / 2^n)"),
        ParamSpec::Bool("adc_bipolar", false).doc("raw: levels -2^(n-1) .. 2^(n-1)-1"),
        ParamSpec::Double("adc_gain", 1.0).range(-1e6, 1e6).doc("raw: amplifier gain A"),
        ParamSpec::DoubleList("adc_scale_factor_v_per_unit", {1, 1, 1, 1, 1, 1})
            .size(6)
            .doc("raw: SF of dl_0..dl_5 (gyro x y z, accel x y z) in V per unit of `units`"),
        ParamSpec::DoubleList("adc_offset_v", {0, 0, 0, 0, 0, 0})
            .size(6)
            .withUnit("V")
            .doc("raw: null offsets O_0 of each channel"),
        ParamSpec::DoubleList("adc_offset_temperature_coefficient_v_per_c", {0, 0, 0, 0, 0, 0})
            .size(6)
            .doc("raw: a_T of each channel's offset"),
        ParamSpec::Double("adc_reference_temperature_c", 25.0)
            .range(-100, 200)
            .withUnit("degC")
            .doc("raw: T_ref of the offsets"),
    };
    s.params.insert(s.params.end(), more.begin(), more.end());
    s.topics = {{"out", Direction::kPublish, runtime::WireTraits<msg::Imu>::name, "imu",
                 QosRole::kSensor, "calibrated IMU samples in the body frame"}};
    return s;
  }

  void configure() override {
    configureCommon("imu");
    const auto& p = params();
    out_ = advertise<msg::Imu>("out");
    gyro_.configure(p, "gyro", "dps", M_PI / 180);
    accel_.configure(p, "accel", "mps2", 1.0);
    max_rate_ = p.getDouble("max_rate_radps");
    max_force_ = p.getDouble("max_specific_force_mps2");
    const double rate = p.getDouble("nominal_rate_hz");
    const double ng = p.getDouble("gyro_noise_density_dps_rthz") * M_PI / 180;
    const double na = p.getDouble("accel_noise_density_mps2_rthz");
    var_gyro_ = ng * ng * rate;
    var_accel_ = na * na * rate;
    const auto& units = p.getMap("units");
    auto unit = [&](const char* q, const char* def) {
      return unitFactor(q, units.count(q) ? units.at(q) : def);
    };
    const double fg = unit("gyro", "rad/s"), fa = unit("accel", "m/s2");
    if (live()) {
      const std::string topic = rosTopic();
      subscribeTopic<sensor_msgs::msg::Imu>(topic, rosQos(),
                                            [this, topic](const sensor_msgs::msg::Imu& m) {
                                              if (fromRos(topic, m)) publishPrepared();
                                            });
    } else if (source() == "mcap") {
      auto src = openMcap(mcapWants(p));
      if (src->typeOf(0) == runtime::WireTraits<msg::Imu>::name)
        table_ = mcapRows(std::move(src), kFields, kNative);
      else
        mcap_ = std::move(src);
    } else if (source() == "sim") {
      const scenario::Scenario sc = scenario::loadScenarioFile(p.getString("scenario"));
      sim_.emplace(sc.trajectory, sc.imu);
      length_ns_ = sim::Trajectory(sc.trajectory).durationNs();
      logFaults(sim_->faults());
    } else if (source() == "replay") {
      std::map<std::string, double> f = {{"gyro_x", fg},      {"gyro_y", fg},  {"gyro_z", fg},
                                         {"accel_x", fa},     {"accel_y", fa}, {"accel_z", fa},
                                         {"temperature", 1.0}};
      table_ = openTable("imu.csv", kFields, kNative, f, {"temperature"});
    } else {  // raw
      std::map<std::string, std::string> native;
      std::map<std::string, double> f;
      for (const auto& k : kRawFields) {
        native[k] = k == "temperature" ? "temperature_c" : k;
        f[k] = 1.0;
      }
      table_ = openTable("raw_imu.csv", kRawFields, native, f, {"temperature"});
      const auto& sf = p.getDoubleList("adc_scale_factor_v_per_unit");
      const auto& off = p.getDoubleList("adc_offset_v");
      const auto& tc = p.getDoubleList("adc_offset_temperature_coefficient_v_per_c");
      for (int i = 0; i < 6; ++i) {
        sensors::DigitalLevelConverter::Config c;
        c.bits = static_cast<int>(p.getInt("adc_bits"));
        c.v_ref = p.getDouble("adc_vref_v");
        c.bipolar = p.getBool("adc_bipolar");
        c.gain = p.getDouble("adc_gain");
        c.scale_factor = sf[static_cast<std::size_t>(i)];
        c.offset.offset0 = off[static_cast<std::size_t>(i)];
        c.offset.coefficient = tc[static_cast<std::size_t>(i)];
        c.offset.reference_c = p.getDouble("adc_reference_temperature_c");
        adc_[i].configure(c);
        adc_si_[i] = i < 3 ? fg : fa;
      }
    }
  }

 private:
  // Source mcap: the topic, as the ROS 2 message or the project's own.
  static std::vector<McapTopics::Want> mcapWants(const runtime::Params& p) {
    using runtime::WireTraits;
    return {{p.getString("topic"),
             {WireTraits<msg::Imu>::name, WireTraits<sensor_msgs::msg::Imu>::name},
             "topic"}};
  }
  // The next finite row of the file, in SI units before calibration; false at its end.
  bool readRow(Eigen::Vector3d* w, Eigen::Vector3d* f, double* temp) {
    for (;;) {
      if (!nextRow(*table_, t_ns_, row_)) return false;
      bool finite = true;
      for (std::size_t i = 0; i + 1 < row_.size(); ++i)
        if (!std::isfinite(row_[i])) {
          reject("non_finite", table_->where() + ": " +
                                   (source() == "raw" ? kRawFields[i] : kFields[i]) +
                                   " is not finite");
          finite = false;
          break;
        }
      if (finite) break;
    }
    *temp = row_[6];
    if (source() == "raw") {
      double v[6];
      for (int i = 0; i < 6; ++i)
        v[i] = adc_[i].toPhysical(std::llround(row_[static_cast<std::size_t>(i)]),
                                  std::isfinite(*temp) ? *temp : 25.0) *
               adc_si_[i];
      *w = Eigen::Vector3d(v[0], v[1], v[2]);
      *f = Eigen::Vector3d(v[3], v[4], v[5]);
    } else {
      *w = Eigen::Vector3d(row_[0], row_[1], row_[2]);
      *f = Eigen::Vector3d(row_[3], row_[4], row_[5]);
    }
    return true;
  }

  // Source ros2 (on the strand) and mcap (on the streaming thread): one sensor_msgs/Imu (FLU)
  // -> the calibrated FRD body sample, prepared for publishPrepared(); false when rejected.
  bool fromRos(const std::string& topic, const sensor_msgs::msg::Imu& m) {
    int64_t t = 0;
    if (!rosSampleTime(m.header(), topic, &t)) return false;
    if (!ros2::finite(m.angular_velocity()) || !ros2::finite(m.linear_acceleration())) {
      reject("non_finite", topic + ": angular_velocity or linear_acceleration is not finite");
      return false;
    }
    const auto kg = ros2::covarianceKind(m.angular_velocity_covariance());
    const auto ka = ros2::covarianceKind(m.linear_acceleration_covariance());
    if (kg == ros2::CovarianceKind::kMalformed || ka == ros2::CovarianceKind::kMalformed) {
      reject("bad_covariance", topic +
                                   ": a covariance with a non-finite element or a negative "
                                   "variance");
      return false;
    }
    const Eigen::Vector3d w = nav::ros::fluFromFrd() * vec(m.angular_velocity());
    const Eigen::Vector3d f = nav::ros::fluFromFrd() * vec(m.linear_acceleration());
    if (w.cwiseAbs().maxCoeff() > max_rate_ || f.cwiseAbs().maxCoeff() > max_force_) {
      reject("implausible", topic +
                                ": angular rate or specific force beyond max_rate_radps / "
                                "max_specific_force_mps2");
      return false;
    }
    rosAccepted(t);
    ros_sample_ = true;
    t_ns_ = t;
    w_b_ = mounting() * gyro_.apply(w, NAN);
    f_b_ = mounting() * accel_.apply(f, NAN);
    temp_ = NAN;
    // The message's covariances (in the body frame through the mounting) when it gives them;
    // this driver's noise model when it marks them not provided (-1) or unknown (zeros).
    auto cov = [&](const std::array<double, 9>& c, ros2::CovarianceKind k, double var) {
      Eigen::Matrix3d P = Eigen::Matrix3d::Identity() * var;
      if (k == ros2::CovarianceKind::kProvided)
        P = nav::ros::rotateCovariance<3>(mounting(),
                                          ros2::covarianceFromRos(c, nav::ros::fluFromFrd()));
      return P;
    };
    ros_cov_gyro_ = cov(m.angular_velocity_covariance(), kg, var_gyro_);
    ros_cov_accel_ = cov(m.linear_acceleration_covariance(), ka, var_accel_);
    return true;
  }

  bool produce(int64_t* available_ns) override {
    if (mcap_) {  // sensor_msgs/Imu messages of an MCAP file, as a ROS 2 source takes them
      McapTopics::Message m;
      for (;;) {
        if (!mcap_->next(&m)) return false;
        if (!m.sample) {
          reject("undecodable", mcap_->where(m) + ": does not decode as sensor_msgs/msg/Imu");
          continue;
        }
        if (fromRos(mcap_->where(m), *static_cast<const sensor_msgs::msg::Imu*>(m.sample))) break;
      }
      *available_ns = t_ns_;
      return true;
    }
    Eigen::Vector3d w, f;
    double temp = NAN;
    ros_sample_ = false;
    if (sim_) {
      sim::ImuSample s;
      if (!sim_->next(s)) return false;
      t_ns_ = s.t_ns;
      w = s.gyro_radps;
      f = s.accel_mps2;
      temp = s.temperature_c;
    } else {
      for (;;) {
        if (!readRow(&w, &f, &temp)) return false;
        if (w.cwiseAbs().maxCoeff() <= max_rate_ && f.cwiseAbs().maxCoeff() <= max_force_) break;
        reject("implausible", table_->where() +
                                  ": angular rate or specific force beyond max_rate_radps / "
                                  "max_specific_force_mps2");
      }
    }
    w_b_ = mounting() * gyro_.apply(w, temp);
    f_b_ = mounting() * accel_.apply(f, temp);
    temp_ = temp;
    *available_ns = t_ns_;
    return true;
  }

  void publishPrepared() override {
    msg_.header().stamp_ns(t_ns_);
    msg_.header().frame_id("body");
    msg_.angular_rate_radps().x(w_b_.x());
    msg_.angular_rate_radps().y(w_b_.y());
    msg_.angular_rate_radps().z(w_b_.z());
    msg_.specific_force_mps2().x(f_b_.x());
    msg_.specific_force_mps2().y(f_b_.y());
    msg_.specific_force_mps2().z(f_b_.z());
    std::array<double, 9> cg{}, ca{};
    for (int i = 0; i < 9; ++i) {
      const auto k = static_cast<std::size_t>(i);
      cg[k] = ros_sample_ ? ros_cov_gyro_(i / 3, i % 3) : (i % 4 == 0 ? var_gyro_ : 0.0);
      ca[k] = ros_sample_ ? ros_cov_accel_(i / 3, i % 3) : (i % 4 == 0 ? var_accel_ : 0.0);
    }
    msg_.angular_rate_covariance(cg);
    msg_.specific_force_covariance(ca);
    msg_.temperature_c(temp_);
    out_.publish(msg_);
  }
  msg::Imu msg_;
  TriadCalibrationBlock gyro_, accel_;
  double var_gyro_ = 0, var_accel_ = 0;
  std::optional<sim::ImuSim> sim_;
  std::unique_ptr<sensorlog::RowSource> table_;
  std::unique_ptr<McapTopics> mcap_;  // source mcap with sensor_msgs/Imu
  bool ros_sample_ = false;           // the prepared sample is a ROS 2 message (its covariances)
  sensors::DigitalLevelConverter adc_[6];
  double adc_si_[6] = {1, 1, 1, 1, 1, 1};
  std::vector<double> row_;
  int64_t t_ns_ = 0;
  Eigen::Vector3d w_b_, f_b_;
  Eigen::Matrix3d ros_cov_gyro_ = Eigen::Matrix3d::Zero(), ros_cov_accel_ = Eigen::Matrix3d::Zero();
  double temp_ = NAN;
  double max_rate_ = 100, max_force_ = 2000;
};

}  // namespace
}  // namespace fusion::components

using fusion::components::ImuDriver;
FUSION_REGISTER_COMPONENT("imu", ImuDriver)
