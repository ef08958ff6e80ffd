// ahrs: attitude and heading reference from the synchronizer's IMU and magnetometer stream
// (core/nav/ahrs.hpp: gyro-propagated attitude, accelerometer tilt and magnetometer heading
// corrections with rejection and recovery, gyro bias estimation; every gain a time constant in
// seconds). Publishes a Heading (true heading, roll, pitch, their variances) for every IMU sample
// once the attitude is known. The magnetometer is taken as calibrated (the magnetometer driver's
// iron_* parameters).
#include <cmath>
#include <string>
#include <vector>

#include "../common/wire_eigen.hpp"
#include "fusion/nav/ahrs.hpp"
#include "fusion/runtime/component.hpp"

namespace fusion::components {
namespace {

using nav::AhrsConfig;
using nav::AhrsEvent;
using nav::Vec3;
using runtime::ComponentSpec;
using runtime::Direction;
using runtime::ParamSpec;
using runtime::QosRole;

// One row per numeric parameter: its AhrsConfig field (scaled from the parameter's unit).
struct NumericParam {
  const char* name;
  double AhrsConfig::*field;
  double lo, hi, scale;
  const char* unit;
  const char* doc;
};
constexpr double kDeg = nav::kDegToRad;
const std::vector<NumericParam>& numericParams() {
  static const std::vector<NumericParam> p = {
      {"tilt_time_constant_s", &AhrsConfig::tilt_time_constant_s, 0.01, 1e4, 1, "s",
       "time constant of the accelerometer's tilt correction"},
      {"heading_time_constant_s", &AhrsConfig::heading_time_constant_s, 0.01, 1e4, 1, "s",
       "time constant of the magnetometer's heading correction"},
      {"bias_time_constant_s", &AhrsConfig::bias_time_constant_s, 0.1, 1e5, 1, "s",
       "convergence time of the gyro bias learnt from the corrections in motion"},
      {"declination_deg", &AhrsConfig::declination_rad, -180, 180, kDeg, "deg",
       "magnetic declination, east positive (true heading = magnetic + declination)"},
      {"initial_heading_deg", &AhrsConfig::initial_heading_rad, -180, 180, kDeg, "deg",
       "use_magnetometer false: the heading at the start"},
      {"accel_rejection_deg", &AhrsConfig::accel_rejection_deg, 0, 180, 1, "deg",
       "accelerometer not used when its up direction is further from the predicted one"},
      {"accel_magnitude_tolerance_mps2", &AhrsConfig::accel_magnitude_tolerance_mps2, 0, 1e3, 1,
       "m/s^2", "accelerometer not used when | |f| - g | exceeds this"},
      {"accel_recovery_s", &AhrsConfig::accel_recovery_s, 0, 1e4, 1, "s",
       "rejected this long: a calm sample (see the next) re-levels whatever its angle"},
      {"accel_recovery_tolerance_mps2", &AhrsConfig::accel_recovery_tolerance_mps2, 0, 1e3, 1,
       "m/s^2", "| |f| - g | of a sample that may end a rejection"},
      {"mag_rejection_deg", &AhrsConfig::mag_rejection_deg, 0, 180, 1, "deg",
       "a clean field's heading innovation beyond this (or 3 sigma) is not used"},
      {"mag_recovery_s", &AhrsConfig::mag_recovery_s, 0, 1e4, 1, "s",
       "a clean field rejected by its innovation this long resets the heading"},
      {"field_reference_uT", &AhrsConfig::field_reference_uT, 0, 1e4, 1, "uT",
       "the undisturbed field magnitude; 0: learnt over field_learning_s"},
      {"inclination_reference_deg", &AhrsConfig::inclination_reference_deg, -90, 90, 1, "deg",
       "the undisturbed inclination (positive down); used when field_reference_uT > 0"},
      {"field_learning_s", &AhrsConfig::field_learning_s, 0, 1e4, 1, "s",
       "magnetometer time after the start over which the reference is averaged"},
      {"field_magnitude_tolerance_percent", &AhrsConfig::field_magnitude_tolerance_percent, 0, 1e3,
       1, "%", "field magnitude further from the reference: disturbed, heading held"},
      {"field_inclination_tolerance_deg", &AhrsConfig::field_inclination_tolerance_deg, 0, 180, 1,
       "deg", "inclination further from the reference: disturbed, heading held"},
      {"stationary_rate_dps", &AhrsConfig::stationary_rate_dps, 0, 1e3, 1, "deg/s",
       "at rest: the low-passed rate stays within this of its value when the rest began"},
      {"stationary_time_s", &AhrsConfig::stationary_time_s, 0, 1e4, 1, "s",
       "at rest this long: the gyro bias follows the measured rate"},
      {"stationary_bias_time_constant_s", &AhrsConfig::stationary_bias_time_constant_s, 0.01, 1e4,
       1, "s", "time constant of the bias at rest (after the first rest's mean)"},
      {"max_bias_dps", &AhrsConfig::max_bias_dps, 0, 1e3, 1, "deg/s",
       "largest gyro bias per axis (the estimate is clipped; a faster rest is motion)"},
      {"gyro_noise_dps_per_rthz", &AhrsConfig::gyro_noise_dps_per_rthz, 0, 100, 1, "deg/s/sqrt(Hz)",
       "gyro angle random walk (variances)"},
      {"gyro_bias_initial_std_dps", &AhrsConfig::gyro_bias_initial_std_dps, 0, 100, 1, "deg/s",
       "gyro bias uncertainty before any estimate (variances)"},
      {"gyro_bias_std_dps", &AhrsConfig::gyro_bias_std_dps, 0, 100, 1, "deg/s",
       "residual gyro bias once estimated: bias instability (variances, drift while held)"},
      {"accel_noise_mps2", &AhrsConfig::accel_noise_mps2, 1e-6, 1e3, 1, "m/s^2",
       "accelerometer noise per sample, vibration included"},
      {"mag_noise_uT", &AhrsConfig::mag_noise_uT, 1e-6, 1e4, 1, "uT",
       "magnetometer noise per sample"},
  };
  return p;
}

class Ahrs : public runtime::Component {
 public:
  static ComponentSpec describe() {
    ComponentSpec s;
    s.summary =
        "attitude and heading reference: gyro-propagated attitude, accelerometer and "
        "magnetometer corrections with disturbance rejection, gyro bias";
    const AhrsConfig d;
    for (const auto& n : numericParams())
      s.params.push_back(ParamSpec::Double(n.name, d.*n.field / n.scale)
                             .range(n.lo, n.hi)
                             .withUnit(n.unit)
                             .doc(n.doc));
    s.params.push_back(ParamSpec::Bool("use_magnetometer", true)
                           .doc("false: 6-axis, the heading from the gyros alone"));
    s.params.push_back(ParamSpec::Double("not_initialized_warning_s", 10)
                           .range(0, 1e5)
                           .withUnit("s")
                           .doc("IMU data time without an attitude before it is a problem"));
    s.params.push_back(ParamSpec::Double("disturbance_warning_s", 10)
                           .range(0, 1e5)
                           .withUnit("s")
                           .doc("a magnetic disturbance this long is warned (and its end)"));
    s.topics = {
        {"in", Direction::kSubscribe, runtime::WireTraits<msg::SyncedSample>::name, "sync",
         QosRole::kSensor, "ordered IMU and magnetometer samples"},
        {"out", Direction::kPublish, runtime::WireTraits<msg::Heading>::name, "{instance}/heading",
         QosRole::kEstimate, "true heading, roll, pitch and variances at every IMU sample"},
    };
    return s;
  }

  void configure() override {
    const auto& p = params();
    AhrsConfig c;
    for (const auto& n : numericParams())
      c.*n.field = p.getDouble(n.name) * n.scale;
    c.use_magnetometer = p.getBool("use_magnetometer");
    ahrs_ = nav::Ahrs(c);
    init_warn_ns_ = std::llround(p.getDouble("not_initialized_warning_s") * 1e9);
    disturb_warn_ns_ = std::llround(p.getDouble("disturbance_warning_s") * 1e9);
    out_ = advertise<msg::Heading>("out");
    subscribe<msg::SyncedSample>("in", [this](const msg::SyncedSample& m) {
      if (!m.imu().empty())
        onImu(m.header().stamp_ns(), m.imu()[0]);
      else if (!m.mag().empty())
        onMag(m.header().stamp_ns(), vec(m.mag()[0].field_uT()));
    });
  }

  void stop() override {
    if (!ahrs_.state().initialized && imu_seen_)
      setProblem("not initialized", "no attitude over the whole run: " + whyNot());
    else if (ahrs_.config().use_magnetometer && imu_seen_ && counter("mag_used") == 0)
      setProblem("magnetometer never used", "no magnetometer sample was used over the run (" +
                                                std::to_string(counter("mag_samples")) +
                                                " received): the heading is the "
                                                "gyros' alone");
  }

 private:
  void onImu(int64_t t, const msg::Imu& m) {
    if (!imu_seen_) first_imu_ns_ = t;
    imu_seen_ = true;
    ++counter("imu_samples");
    const Vec3 f = vec(m.specific_force_mps2());
    last_f_norm_ = f.norm();
    const AhrsEvent e = ahrs_.updateImu(t, vec(m.angular_rate_radps()), f);
    count(e, "imu_rejected");
    const auto& s = ahrs_.state();
    if (!s.initialized) {
      if (t - first_imu_ns_ >= init_warn_ns_ + next_init_warn_ns_) {
        next_init_warn_ns_ += 60'000'000'000;
        setProblem("not initialized", "no attitude after " +
                                          std::to_string(std::llround((t - first_imu_ns_) * 1e-9)) +
                                          " s of IMU data: " + whyNot());
      }
      return;
    }
    if (!was_initialized_) {
      was_initialized_ = true;
      clearProblem("not initialized");
    }
    const nav::EulerZYX a = ahrs_.euler();
    msg::Heading h;
    h.header().stamp_ns(t);
    h.header().frame_id("ned");
    h.heading_rad(nav::wrapAngle(a.yaw));
    h.heading_variance_rad2(s.heading_variance_rad2);
    h.roll_rad(a.roll);
    h.pitch_rad(a.pitch);
    h.tilt_variance_rad2(s.tilt_variance_rad2);
    out_.publish(h);
    ++counter("published");
  }

  void onMag(int64_t t, const Vec3& field) {
    ++counter("mag_samples");
    const AhrsEvent e = ahrs_.updateMag(t, field);
    count(e, "mag_rejected");
    if (e == AhrsEvent::kUsed || e == AhrsEvent::kFieldLearning || e == AhrsEvent::kMagRecovered)
      ++counter("mag_used");
    // A disturbance: warned once it lasts disturbance_warning_s, and its end.
    if (e == AhrsEvent::kFieldDisturbed) {
      if (disturbed_since_ < 0) disturbed_since_ = t;
      if (!disturbance_warned_ && t - disturbed_since_ >= disturb_warn_ns_) {
        disturbance_warned_ = true;
        log().warn("magnetic disturbance since t = ", std::to_string(disturbed_since_ * 1e-9),
                   " s: |B| ", field.norm(), " uT against ", ahrs_.state().field_uT,
                   " uT; the heading is held on the gyros (sigma now ",
                   std::sqrt(ahrs_.state().heading_variance_rad2) / kDeg, " deg)");
      }
    } else if (disturbed_since_ >= 0 && (e == AhrsEvent::kUsed || e == AhrsEvent::kMagRecovered)) {
      if (disturbance_warned_)
        log().info("magnetometer usable again at t = ", std::to_string(t * 1e-9), " s after ",
                   (t - disturbed_since_) * 1e-9, " s of disturbance");
      disturbed_since_ = -1;
      disturbance_warned_ = false;
    }
  }

  void count(AhrsEvent e, const char* non_finite) {
    switch (e) {
      case AhrsEvent::kNonFinite:
        ++counter(non_finite);
        break;
      case AhrsEvent::kAccelMagnitude:
        ++counter("accel_rejected_magnitude");
        break;
      case AhrsEvent::kAccelAngle:
        ++counter("accel_rejected_angle");
        break;
      case AhrsEvent::kAccelRecovered:
        ++counter("accel_recovered");
        break;
      case AhrsEvent::kFieldDisturbed:
        ++counter("mag_rejected_disturbed");
        break;
      case AhrsEvent::kMagInnovation:
        ++counter("mag_rejected_innovation");
        break;
      case AhrsEvent::kMagRecovered:
        ++counter("mag_recovered");
        break;
      default:
        break;
    }
  }

  std::string whyNot() {
    if (!ahrs_.state().tilt_known) {
      if (counter("imu_rejected") == counter("imu_samples"))
        return "every IMU sample was non-finite";
      return "no accelerometer sample within accel_magnitude_tolerance_mps2 of g (last |f| = " +
             std::to_string(last_f_norm_) + " m/s^2: is the unit m/s^2? is it always moving?)";
    }
    if (counter("mag_samples") == 0)
      return "no magnetometer sample (is the magnetometer in the synchronizer's streams? or set "
             "use_magnetometer: false)";
    return "no usable magnetometer sample among " + std::to_string(counter("mag_samples")) +
           " (non-finite, or a field too weak to give a direction)";
  }

  nav::Ahrs ahrs_;
  runtime::Publisher<msg::Heading> out_;
  int64_t first_imu_ns_ = 0, init_warn_ns_ = 0, next_init_warn_ns_ = 0, disturb_warn_ns_ = 0,
          disturbed_since_ = -1;
  double last_f_norm_ = 0;
  bool imu_seen_ = false, was_initialized_ = false, disturbance_warned_ = false;
};

}  // namespace
}  // namespace fusion::components

using fusion::components::Ahrs;
FUSION_REGISTER_COMPONENT("ahrs", Ahrs)
