// compass: tilt-compensated magnetic heading (the seed's method, core/nav/compass.hpp) from the
// synchronizer's stream. Tilt comes from a complementary filter (gyro Euler rates + accelerometer
// levelling, core/estimation TiltComplementaryFilter, weight `alpha`), so the heading stays
// usable under motion; the accelerometer is not used while |f| is off gravity by more than
// accel_rejection_mps2. The magnetometer is corrected for hard and soft iron (m = S m~ - b),
// levelled with the tilt, and the declination gives the true heading. A sample whose field
// magnitude or inclination is out of bounds is a magnetic disturbance: rejected and counted.
// Heading variance: sigma_m^2 / B_h^2 (field noise across the horizontal field) plus
// tan(I)^2 sigma_tilt^2 (a tilt error about the horizontal field's normal turns into heading),
// sigma_tilt^2 = sigma_acc^2 / g^2 (1 - alpha) / (1 + alpha) (the complementary filter's
// steady-state share of the accelerometer's white noise).
#include <cmath>
#include <cstdio>

#include "../common/wire_eigen.hpp"
#include "fusion/estimation/digital_filters.hpp"
#include "fusion/nav/compass.hpp"
#include "fusion/nav/magnetic_disturbance.hpp"
#include "fusion/runtime/component.hpp"
#include "fusion/sensors/error_model.hpp"

namespace fusion::components {
namespace {

using nav::Vec3;
using runtime::ComponentSpec;
using runtime::Direction;
using runtime::ParamSpec;
using runtime::QosRole;
constexpr double kDeg = nav::kDegToRad;

class Compass : public runtime::Component {
 public:
  static ComponentSpec describe() {
    ComponentSpec s;
    s.summary = "tilt-compensated magnetic compass with a complementary-filtered tilt";
    s.params = {
        ParamSpec::Double("alpha", 0.98)
            .range(0, 1)
            .doc("gyro weight of the tilt complementary filter (per IMU sample)"),
        ParamSpec::Double("accel_rejection_mps2", 1.0)
            .range(0, 100)
            .withUnit("m/s^2")
            .doc("no accelerometer levelling while | |f| - g | exceeds this (0 = always level)"),
        ParamSpec::Double("declination_deg", 0.0)
            .range(-180, 180)
            .withUnit("deg")
            .doc("magnetic declination, east positive"),
        ParamSpec::DoubleList("hard_iron_uT", {0, 0, 0})
            .size(3)
            .withUnit("uT")
            .doc("hard-iron offset b (body frame)"),
        ParamSpec::DoubleList("soft_iron", {1, 0, 0, 0, 1, 0, 0, 0, 1})
            .size(9)
            .doc("soft-iron matrix S, row-major: m = S (m~ - 0) - b"),
        ParamSpec::DoubleList("field_bounds_uT", {20, 80})
            .size(2)
            .range(0, 1e4)
            .withUnit("uT")
            .doc("field magnitude outside [min, max]: disturbed"),
        ParamSpec::Double("expected_inclination_deg", 0.0)
            .range(-90, 90)
            .withUnit("deg")
            .doc("expected inclination; 0 with inclination_tolerance_deg 90 disables the check"),
        ParamSpec::Double("inclination_tolerance_deg", 90)
            .range(0, 180)
            .withUnit("deg")
            .doc("inclination further from the expected one: disturbed"),
        ParamSpec::Double("mag_noise_std_uT", 0.3)
            .range(0, 1e3)
            .withUnit("uT")
            .doc("magnetometer noise for the heading variance"),
        ParamSpec::Double("accel_noise_std_mps2", 0.02)
            .range(0, 100)
            .withUnit("m/s^2")
            .doc("accelerometer noise per sample for the tilt variance"),
    };
    s.topics = {
        {"in", Direction::kSubscribe, runtime::WireTraits<msg::SyncedBatch>::name, "sync",
         QosRole::kSensor, "ordered IMU and magnetometer samples"},
        {"out", Direction::kPublish, runtime::WireTraits<msg::Heading>::name, "{instance}/heading",
         QosRole::kEstimate, "true heading, tilt and variances"},
    };
    return s;
  }

  void configure() override {
    const auto& p = params();
    roll_.configure({p.getDouble("alpha")});
    pitch_.configure({p.getDouble("alpha")});
    alpha_ = p.getDouble("alpha");
    reject_ = p.getDouble("accel_rejection_mps2");
    declination_ = p.getDouble("declination_deg") * kDeg;
    const auto& b = p.getDoubleList("hard_iron_uT");
    const auto& S = p.getDoubleList("soft_iron");
    nav::Mat3 Sm;
    for (int r = 0; r < 3; ++r)
      for (int c = 0; c < 3; ++c)
        Sm(r, c) = S[static_cast<std::size_t>(3 * r + c)];
    iron_.configure(Sm, Vec3(b[0], b[1], b[2]));
    nav::MagneticDisturbanceConfig field;  // bounds and a given inclination; no magnitude test
    field.min_field = p.getDoubleList("field_bounds_uT")[0];
    field.max_field = p.getDoubleList("field_bounds_uT")[1];
    field.inclination_tolerance_rad = p.getDouble("inclination_tolerance_deg") * kDeg;
    field_test_ = nav::MagneticDisturbance(field);
    field_test_.setReference(0, p.getDouble("expected_inclination_deg") * kDeg);
    sm_ = p.getDouble("mag_noise_std_uT");
    sa_ = p.getDouble("accel_noise_std_mps2");
    out_ = advertise<msg::Heading>("out");
    subscribe<msg::SyncedBatch>("in", [this](const msg::SyncedBatch& batch) {
      for (const auto& m : batch.samples()) {
        if (!m.imu().empty())
          onImu(m.header().stamp_ns(), m.imu()[0]);
        else if (!m.mag().empty())
          onMag(m.header().stamp_ns(), vec(m.mag()[0].field_uT()));
      }
    });
  }

  void start() override { ran_ = true; }
  // A compass that published nothing is a problem of the run, with why.
  void stop() override {
    if (!ran_ || counter("published") > 0) return;
    const auto& b = params().getDoubleList("field_bounds_uT");
    char why[300];
    std::snprintf(why, sizeof why,
                  "no heading over the whole run: %lld magnetometer sample(s), %lld refused as "
                  "disturbed (field_bounds_uT [%g, %g], inclination_tolerance_deg %g)%s",
                  static_cast<long long>(mag_seen_),
                  static_cast<long long>(counter("mag_rejected_disturbed")), b[0], b[1],
                  params().getDouble("inclination_tolerance_deg"),
                  roll_.initialized() ? "" : "; never levelled (no accelerometer tilt)");
    setProblem("no heading", why);
  }

 private:
  void onImu(int64_t t, const msg::Imu& m) {
    const Vec3 w = vec(m.angular_rate_radps()), f = vec(m.specific_force_mps2());
    if (!w.allFinite() || !f.allFinite()) {
      ++counter("imu_rejected");
      return;
    }
    nav::Tilt acc;
    const bool level = nav::tiltFromAccelerometer(f, acc, 1.0) == estimation::Status::kOk &&
                       (reject_ <= 0 || std::abs(f.norm() - 9.80665) <= reject_);
    // One step per sample: a gap longer than 1 s is held to 1 s, and counted (a stamp far
    // ahead cannot make the filters take an arbitrary step).
    double dt = have_t_ ? static_cast<double>(t - last_t_) * 1e-9 : 0.0;
    if (dt > 1.0) {
      ++counter("imu_rejected_span");
      dt = 1.0;
    }
    last_t_ = t;
    have_t_ = true;
    const double ph = roll_.value(), th = pitch_.value();
    // Euler-angle rates of roll and pitch from the body rates.
    const double roll_rate = w.x() + (w.y() * std::sin(ph) + w.z() * std::cos(ph)) * std::tan(th);
    const double pitch_rate = w.y() * std::cos(ph) - w.z() * std::sin(ph);
    if (level || !roll_.initialized()) {
      if (!level) return;  // no tilt yet
      roll_.update(roll_rate, unwrapNear(acc.roll_rad, ph), dt);
      pitch_.update(pitch_rate, acc.pitch_rad, dt);
    } else {  // propagate with the gyro only
      ++counter("accel_rejected_dynamic");
      roll_.update(roll_rate, roll_.value() + roll_rate * dt, dt);
      pitch_.update(pitch_rate, pitch_.value() + pitch_rate * dt, dt);
    }
  }

  static double unwrapNear(double a, double ref) { return ref + nav::wrapAngle(a - ref); }

  void onMag(int64_t t, const Vec3& raw) {
    ++mag_seen_;
    if (!roll_.initialized() || !raw.allFinite()) return;
    const Vec3 m = iron_.calibrate(raw);
    nav::CompassSolution cs;
    const nav::Tilt tilt{nav::wrapAngle(roll_.value()), pitch_.value()};
    if (nav::headingFromTilt(tilt, m, declination_, cs) != estimation::Status::kOk ||
        !field_test_.inBounds(cs.field_norm) ||
        field_test_.test(t, cs.field_norm, cs.inclination_rad) != nav::MagneticVerdict::kClean) {
      ++counter("mag_rejected_disturbed");
      return;
    }
    const double bh = cs.m_level.head<2>().norm();
    const double var_tilt = std::pow(sa_ / 9.80665, 2) * (1 - alpha_) / std::max(1e-12, 1 + alpha_);
    msg::Heading h;
    h.header().stamp_ns(t);
    h.header().frame_id("ned");
    h.heading_rad(cs.heading_rad);
    h.heading_variance_rad2(std::pow(sm_ / std::max(bh, 1e-9), 2) +
                            std::pow(std::tan(cs.inclination_rad), 2) * var_tilt);
    h.roll_rad(tilt.roll_rad);
    h.pitch_rad(tilt.pitch_rad);
    h.tilt_variance_rad2(var_tilt);
    out_.publish(h);
    ++counter("published");
  }

  estimation::TiltComplementaryFilter roll_, pitch_;
  sensors::TriadCalibration iron_;
  runtime::Publisher<msg::Heading> out_;
  double alpha_ = 0.98, reject_ = 1, declination_ = 0, sm_ = 0, sa_ = 0;
  nav::MagneticDisturbance field_test_;
  int64_t last_t_ = 0, mag_seen_ = 0;
  bool have_t_ = false, ran_ = false;
};

}  // namespace
}  // namespace fusion::components

using fusion::components::Compass;
FUSION_REGISTER_COMPONENT("compass", Compass)
