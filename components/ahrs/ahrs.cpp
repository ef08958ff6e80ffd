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
#include "ahrs_spec.hpp"
#include "fusion/nav/ahrs.hpp"
#include "fusion/runtime/component.hpp"

namespace fusion::components {
namespace {

using ahrs::numericParams;
using nav::AhrsConfig;
using nav::AhrsEvent;
using nav::Vec3;
using runtime::ComponentSpec;
using runtime::Direction;
using runtime::ParamSpec;
using runtime::QosRole;
constexpr double kDeg = nav::kDegToRad;

class Ahrs : public runtime::Component {
 public:
  static ComponentSpec describe() { return ahrs::describe(); }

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
    subscribe<msg::SyncedBatch>("in", [this](const msg::SyncedBatch& b) {
      for (const auto& m : b.samples()) {
        if (!m.imu().empty())
          onImu(m.header().stamp_ns(), m.imu()[0]);
        else if (!m.mag().empty())
          onMag(m.header().stamp_ns(), vec(m.mag()[0].field_uT()));
      }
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
    // The work of one sample is one step: a gap longer than 1 s is not integrated across (the
    // core holds the step to 1 s; nav::Ahrs::updateImu), and counted.
    if (imu_seen_ && t - last_imu_ns_ > 1'000'000'000) ++counter("imu_rejected_span");
    last_imu_ns_ = t;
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
  int64_t last_imu_ns_ = 0;
  bool imu_seen_ = false, was_initialized_ = false, disturbance_warned_ = false;
};

}  // namespace
}  // namespace fusion::components

using fusion::components::Ahrs;
FUSION_REGISTER_COMPONENT("ahrs", Ahrs)
