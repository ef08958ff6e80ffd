// The synchronizer's samples (synchronizer_samples.hpp).
#include "synchronizer_samples.hpp"

#include <cmath>
#include <string>

namespace fusion::components::synchronizer {
namespace {

std::array<double, 3> arr(const msg::Vector3& v) {
  return {v.x(), v.y(), v.z()};
}
msg::Vector3 lerp(const msg::Vector3& a, const msg::Vector3& b, double f) {
  msg::Vector3 r;
  r.x(a.x() + (b.x() - a.x()) * f);
  r.y(a.y() + (b.y() - a.y()) * f);
  r.z(a.z() + (b.z() - a.z()) * f);
  return r;
}

}  // namespace

time::MergeConfig mergeConfig(const runtime::Params& p) {
  time::MergeConfig mc;
  mc.reorder_window_ns = std::llround(p.getDouble("reorder_window_ms") * 1e6);
  mc.silence_timeout_ns = std::llround(p.getDouble("max_wait_ms") * 1e6);
  mc.max_future_ns = std::llround(p.getDouble("max_future_s") * 1e9);
  mc.stream.step_intervals = p.getDouble("jump_intervals");
  mc.stream.confirm_span_ns = std::llround(p.getDouble("jump_confirm_s") * 1e9);
  mc.silent_holdback_ns = std::llround(p.getDouble("silent_holdback_ms") * 1e6);
  return mc;
}

sensors::SampleLimits sampleLimits(const runtime::Params& p) {
  sensors::SampleLimits l;
  l.max_rate_radps = p.getDouble("max_rate_radps");
  l.max_specific_force_mps2 = p.getDouble("max_specific_force_mps2");
  l.max_field_uT = p.getDouble("max_field_uT");
  l.max_altitude_m = p.getDouble("max_altitude_m");
  l.max_speed_mps = p.getDouble("max_speed_mps");
  l.max_abs_temperature_c = p.getDouble("max_abs_temperature_c");
  l.max_satellites = static_cast<int>(p.getInt("max_satellites"));
  return l;
}

sensors::SampleVerdict check(const msg::Imu& m, const sensors::SampleLimits& l) {
  return sensors::checkImu(arr(m.angular_rate_radps()), arr(m.specific_force_mps2()),
                           m.angular_rate_covariance(), m.specific_force_covariance(),
                           m.temperature_c(), l);
}

sensors::SampleVerdict check(const msg::MagneticField& m, const sensors::SampleLimits& l) {
  return sensors::checkMag(arr(m.field_uT()), m.covariance(), l);
}

sensors::SampleVerdict check(const msg::GnssFix& m, const sensors::SampleLimits& l) {
  return sensors::checkGnssFix(m.lat_deg(), m.lon_deg(), m.alt_m(), arr(m.velocity_ned_mps()),
                               m.position_covariance_ned(), m.velocity_covariance_ned(), l);
}

sensors::SampleVerdict check(const msg::GnssRaw& m, const sensors::SampleLimits& l) {
  sensors::SampleVerdict v;
  if (static_cast<long>(m.satellites().size()) > l.max_satellites)
    v = {sensors::SampleFault::kOutOfRange,
         "satellites (" + std::to_string(m.satellites().size()) + ")"};
  for (const auto& sat : m.satellites()) {
    if (!v.ok()) break;
    v = sensors::checkRawSatellite({sat.pseudorange_m(), sat.pseudorange_variance_m2(),
                                    sat.range_rate_mps(), sat.range_rate_variance_m2ps2(),
                                    arr(sat.sat_position_ecef_m()),
                                    arr(sat.sat_velocity_ecef_mps()), sat.sat_clock_bias_m()});
    if (!v.ok()) v.field = "satellites[G" + std::to_string(int(sat.prn())) + "]." + v.field;
  }
  return v;
}

msg::SyncedSample interpolate(const msg::SyncedSample& a, const msg::SyncedSample& b, double f) {
  msg::SyncedSample r = b;
  if (!a.mag().empty() && !b.mag().empty())
    r.mag()[0].field_uT(lerp(a.mag()[0].field_uT(), b.mag()[0].field_uT(), f));
  if (!a.gnss().empty() && !b.gnss().empty()) {
    auto& g = r.gnss()[0];
    const auto& ga = a.gnss()[0];
    const auto& gb = b.gnss()[0];
    g.lat_deg(ga.lat_deg() + (gb.lat_deg() - ga.lat_deg()) * f);
    g.lon_deg(ga.lon_deg() + (gb.lon_deg() - ga.lon_deg()) * f);
    g.alt_m(ga.alt_m() + (gb.alt_m() - ga.alt_m()) * f);
    g.velocity_ned_mps(lerp(ga.velocity_ned_mps(), gb.velocity_ned_mps(), f));
  }
  if (!a.imu().empty() && !b.imu().empty()) {
    auto& m = r.imu()[0];
    m.angular_rate_radps(lerp(a.imu()[0].angular_rate_radps(), b.imu()[0].angular_rate_radps(), f));
    m.specific_force_mps2(
        lerp(a.imu()[0].specific_force_mps2(), b.imu()[0].specific_force_mps2(), f));
  }
  return r;
}

}  // namespace fusion::components::synchronizer
