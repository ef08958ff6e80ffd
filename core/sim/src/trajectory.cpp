#include "fusion/sim/trajectory.hpp"

#include <algorithm>
#include <cmath>
#include <mutex>
#include <set>
#include <string>

#include "fusion/estimation/status.hpp"
#include "fusion/nav/strapdown.hpp"

namespace fusion::sim {

namespace {
constexpr double kG0 = 9.80665;  // shape constant of the multicopter tilt law
constexpr double kMaxStep_s = 1e-3;

double smoothstep(double x) {
  return x * x * (3.0 - 2.0 * x);
}
double smoothstepDerivative(double x) {
  return 6.0 * x * (1.0 - x);
}

// Every field of a configuration, bit for bit: equal keys, equal trajectories.
std::string validationKey(const TrajectoryConfig& c) {
  std::string k;
  auto put = [&k](double v) { k.append(reinterpret_cast<const char*>(&v), sizeof v); };
  k.push_back(static_cast<char>(c.vehicle));
  for (double v : {c.start.lat_rad, c.start.lon_rad, c.start.h_m, c.heading_rad, c.speed_mps,
                   c.flight_path_rad})
    put(v);
  for (const Segment& s : c.segments) {
    k += s.type;
    k.push_back('\0');
    for (double v :
         {s.duration_s, s.accel_mps2, s.turn_rate_radps, s.pitch_rate_radps, s.transition_s})
      put(v);
  }
  return k;
}
std::mutex& validatedMutex() {
  static std::mutex m;
  return m;
}
std::set<std::string>& validated() {
  static std::set<std::string> s;
  return s;
}

[[noreturn]] void fail(std::size_t i, const Segment& s, const std::string& rule) {
  throw estimation::ConfigError("segments[" + std::to_string(i) + "] (" + s.type + ")", rule,
                                s.type);
}
}  // namespace

Trajectory::Trajectory(TrajectoryConfig config) : config_(std::move(config)) {
  if (config_.segments.empty())
    throw estimation::ConfigError("segments", "at least one is needed", "none");
  if (!(config_.speed_mps >= 0) || !std::isfinite(config_.speed_mps))
    throw estimation::ConfigError("start.speed_mps", "must be >= 0",
                                  std::to_string(config_.speed_mps));
  double t = 0;
  for (std::size_t i = 0; i < config_.segments.size(); ++i) {
    Segment& s = config_.segments[i];
    if (!(s.duration_s > 0) || !std::isfinite(s.duration_s)) fail(i, s, "duration_s must be > 0");
    if (!std::isfinite(s.accel_mps2) || !std::isfinite(s.turn_rate_radps) ||
        !std::isfinite(s.pitch_rate_radps))
      fail(i, s, "commands must be finite");
    if (s.transition_s < 0) s.transition_s = std::min(1.0, s.duration_s / 2);
    if (s.transition_s > s.duration_s) fail(i, s, "transition_s must not exceed duration_s");
    seg_start_s_.push_back(t);
    t += s.duration_s;
  }
  duration_ns_ = std::llround(t * 1e9);
  kin_ = initialKin();
  kin_t_s_ = 0;
  // Validation pass over the whole trajectory (10 ms steps), then back to the start. It
  // integrates the whole trajectory, so it is done once per configuration and process: the
  // drivers, the recorder and the launch-file check each build the same trajectory (it was a
  // third of a fast replay's CPU). The pass depends on the configuration alone.
  const std::string key = validationKey(config_);
  {
    std::lock_guard<std::mutex> lock(validatedMutex());
    if (validated().count(key)) return;
  }
  for (double ts = 0; ts <= t + 1e-9; ts += 0.01) {
    integrateTo(ts);
    int seg = 0;
    const Commands c = commands(ts, &seg);
    const Segment& s = config_.segments[static_cast<std::size_t>(seg)];
    if (kin_.speed < -1e-9)
      fail(static_cast<std::size_t>(seg), s,
           "the speed would become negative at t = " + std::to_string(ts) + " s");
    if (s.type == "stationary" && (std::abs(kin_.speed) > 1e-9 || c.a != 0 || c.r != 0 || c.p != 0))
      fail(static_cast<std::size_t>(seg), s,
           "a stationary segment needs the vehicle at rest and no commands (speed " +
               std::to_string(kin_.speed) + " m/s at t = " + std::to_string(ts) + " s)");
    if (std::abs(kin_.gamma) > 1.4)
      fail(static_cast<std::size_t>(seg), s, "flight-path angle beyond 80 deg");
    if (config_.vehicle == VehicleKind::kMulticopter &&
        (std::abs(c.a) > kG0 * std::tan(1.047) ||
         std::abs(kin_.speed * c.r) > kG0 * std::tan(1.047)))
      fail(static_cast<std::size_t>(seg), s, "multicopter tilt beyond 60 deg");
  }
  kin_ = initialKin();
  kin_t_s_ = 0;
  std::lock_guard<std::mutex> lock(validatedMutex());
  validated().insert(key);
}

Trajectory::Kin Trajectory::initialKin() const {
  return Kin{config_.speed_mps,     config_.heading_rad,   config_.flight_path_rad,
             config_.start.lat_rad, config_.start.lon_rad, config_.start.h_m};
}

Trajectory::Commands Trajectory::commands(double t_s, int* segment) const {
  const auto it = std::upper_bound(seg_start_s_.begin(), seg_start_s_.end(), t_s);
  std::size_t i =
      it == seg_start_s_.begin() ? 0 : static_cast<std::size_t>(it - seg_start_s_.begin() - 1);
  i = std::min(i, config_.segments.size() - 1);
  if (segment) *segment = static_cast<int>(i);
  const Segment& s = config_.segments[i];
  const Segment prev = i == 0 ? Segment{} : config_.segments[i - 1];
  const double tau = t_s - seg_start_s_[i];
  Commands c;
  if (tau >= s.transition_s || s.transition_s <= 0) {
    c.a = s.accel_mps2;
    c.r = s.turn_rate_radps;
    c.p = s.pitch_rate_radps;
    return c;
  }
  const double x = std::max(0.0, tau / s.transition_s);
  const double w = smoothstep(x), dw = smoothstepDerivative(x) / s.transition_s;
  c.a = prev.accel_mps2 + (s.accel_mps2 - prev.accel_mps2) * w;
  c.r = prev.turn_rate_radps + (s.turn_rate_radps - prev.turn_rate_radps) * w;
  c.p = prev.pitch_rate_radps + (s.pitch_rate_radps - prev.pitch_rate_radps) * w;
  c.a_dot = (s.accel_mps2 - prev.accel_mps2) * dw;
  c.r_dot = (s.turn_rate_radps - prev.turn_rate_radps) * dw;
  c.p_dot = (s.pitch_rate_radps - prev.pitch_rate_radps) * dw;
  return c;
}

namespace {
Vec3 velocityNed(double speed, double track, double gamma) {
  return speed * Vec3(std::cos(gamma) * std::cos(track), std::cos(gamma) * std::sin(track),
                      -std::sin(gamma));
}
}  // namespace

Trajectory::Kin Trajectory::derivative(double t_s, const Kin& k) const {
  const Commands c = commands(t_s, nullptr);
  const Vec3 v = velocityNed(k.speed, k.track, k.gamma);
  const Vec3 rate = nav::geodeticRate({k.lat, k.lon, k.h}, v);
  return Kin{c.a, c.r, c.p, rate.x(), rate.y(), rate.z()};
}

void Trajectory::integrateTo(double t_s) {
  if (t_s < kin_t_s_) {
    kin_ = initialKin();
    kin_t_s_ = 0;
  }
  auto axpy = [](const Kin& a, const Kin& d, double h) {
    return Kin{a.speed + h * d.speed, a.track + h * d.track, a.gamma + h * d.gamma,
               a.lat + h * d.lat,     a.lon + h * d.lon,     a.h + h * d.h};
  };
  while (t_s - kin_t_s_ > 1e-12) {
    // Steps end on segment boundaries so the commands are smooth within each step.
    double end = std::min(t_s, kin_t_s_ + kMaxStep_s);
    const auto it = std::upper_bound(seg_start_s_.begin(), seg_start_s_.end(), kin_t_s_ + 1e-12);
    if (it != seg_start_s_.end()) end = std::min(end, *it);
    const double h = end - kin_t_s_;
    const Kin k1 = derivative(kin_t_s_, kin_);
    const Kin k2 = derivative(kin_t_s_ + h / 2, axpy(kin_, k1, h / 2));
    const Kin k3 = derivative(kin_t_s_ + h / 2, axpy(kin_, k2, h / 2));
    const Kin k4 = derivative(end, axpy(kin_, k3, h));
    Kin sum = axpy(axpy(axpy(k1, k2, 2.0), k3, 2.0), k4, 1.0);
    kin_ = axpy(kin_, sum, h / 6);
    kin_t_s_ = end;
  }
}

TruthState Trajectory::at(int64_t t_ns) {
  const double t_s = static_cast<double>(t_ns) * 1e-9;
  integrateTo(t_s);
  return evaluate(t_ns, t_s, kin_);
}

TruthState Trajectory::evaluate(int64_t t_ns, double t_s, const Kin& k) const {
  TruthState s;
  const Commands c = commands(t_s, &s.segment);
  s.t_ns = t_ns;
  s.pos = {k.lat, k.lon, k.h};
  const double cg = std::cos(k.gamma), sg = std::sin(k.gamma);
  const double ct = std::cos(k.track), st = std::sin(k.track);
  s.v_n = velocityNed(k.speed, k.track, k.gamma);
  const Vec3 u(cg * ct, cg * st, -sg);
  const Vec3 du_dtrack(-cg * st, cg * ct, 0);
  const Vec3 du_dgamma(-sg * ct, -sg * st, -cg);
  s.a_n = c.a * u + k.speed * (c.r * du_dtrack + c.p * du_dgamma);

  double roll = 0, pitch = 0, roll_dot = 0, pitch_dot = 0;
  if (config_.vehicle == VehicleKind::kGround) {
    pitch = k.gamma;
    pitch_dot = c.p;
  } else {
    const double x = c.a / kG0;
    pitch = -std::atan(x);
    pitch_dot = -(c.a_dot / kG0) / (1 + x * x);
    const double y = k.speed * c.r / kG0;
    roll = std::atan(y);
    roll_dot = ((c.a * c.r + k.speed * c.r_dot) / kG0) / (1 + y * y);
  }
  const double yaw = k.track, yaw_dot = c.r;
  s.euler = nav::EulerZYX{nav::wrapAngle(yaw), pitch, roll};
  const nav::Mat3 R_nb = nav::dcmFromEuler(nav::EulerZYX{yaw, pitch, roll});
  s.q_nb = nav::quaternionFromDcm(R_nb);
  const double sr = std::sin(roll), cr = std::cos(roll), sp = std::sin(pitch), cp = std::cos(pitch);
  s.w_nb_b = Vec3(roll_dot - yaw_dot * sp, pitch_dot * cr + yaw_dot * sr * cp,
                  -pitch_dot * sr + yaw_dot * cr * cp);
  const Vec3 w_ie = nav::earthRateNed(k.lat);
  const Vec3 w_en = nav::transportRateNed(s.pos, s.v_n);
  const nav::Mat3 R_bn = R_nb.transpose();
  s.w_ib_b = s.w_nb_b + R_bn * (w_ie + w_en);
  s.f_b = R_bn * (s.a_n + (2.0 * w_ie + w_en).cross(s.v_n) - nav::wgs84::gravityNed(k.lat, k.h));
  return s;
}

}  // namespace fusion::sim
