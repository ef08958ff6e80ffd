// The sensor-log form of each wire type: its columns and one message's values
// (docs/formats/sensor-log.md) and fusion::runlog's (nav, health).
#include "log_rows.hpp"

#include <array>
#include <cmath>

#include "fusion/nav/ins_ekf.hpp"
#include "fusion/runlog/health.hpp"
#include "fusion/runlog/nav.hpp"

namespace fusion::components::logrows {

const std::vector<std::string> kImuCols = {"gyro_x_radps", "gyro_y_radps", "gyro_z_radps",
                                           "accel_x_mps2", "accel_y_mps2", "accel_z_mps2",
                                           "temperature_c"};
const std::vector<std::string> kMagCols = {"mag_x_uT", "mag_y_uT", "mag_z_uT"};
const std::vector<std::string> kGnssCols = {
    "lat_deg", "lon_deg", "alt_m",      "vel_n_mps",  "vel_e_mps",  "vel_d_mps", "std_n_m",
    "std_e_m", "std_d_m", "std_vn_mps", "std_ve_mps", "std_vd_mps", "fix_type",  "num_sats"};

std::vector<double> row(const msg::Imu& m) {
  return {m.angular_rate_radps().x(),
          m.angular_rate_radps().y(),
          m.angular_rate_radps().z(),
          m.specific_force_mps2().x(),
          m.specific_force_mps2().y(),
          m.specific_force_mps2().z(),
          m.temperature_c()};
}
std::vector<double> row(const msg::MagneticField& m) {
  return {m.field_uT().x(), m.field_uT().y(), m.field_uT().z()};
}
std::vector<double> row(const msg::GnssFix& m) {
  const auto& p = m.position_covariance_ned();
  const auto& v = m.velocity_covariance_ned();
  return {m.lat_deg(),
          m.lon_deg(),
          m.alt_m(),
          m.velocity_ned_mps().x(),
          m.velocity_ned_mps().y(),
          m.velocity_ned_mps().z(),
          std::sqrt(p[0]),
          std::sqrt(p[4]),
          std::sqrt(p[8]),
          std::sqrt(v[0]),
          std::sqrt(v[4]),
          std::sqrt(v[8]),
          double(m.fix_type()),
          double(m.num_sats())};
}

const std::vector<std::string> kGnssRawCols = {"gps_week",
                                               "gps_tow_s",
                                               "prn",
                                               "pseudorange_m",
                                               "pseudorange_var_m2",
                                               "range_rate_mps",
                                               "range_rate_var_m2ps2",
                                               "cn0_dbhz",
                                               "sat_x_m",
                                               "sat_y_m",
                                               "sat_z_m",
                                               "sat_vx_mps",
                                               "sat_vy_mps",
                                               "sat_vz_mps",
                                               "sat_clock_m",
                                               "sat_clock_drift_mps",
                                               "sat_range_var_m2",
                                               "group_delay_m",
                                               "ionosphere_m",
                                               "troposphere_m",
                                               "elevation_deg",
                                               "azimuth_deg",
                                               "used_in_fix"};
std::vector<double> row(const msg::GnssRaw& m, const msg::GnssSatellite& s) {
  return {double(m.gps_week()),
          m.gps_tow_s(),
          double(s.prn()),
          s.pseudorange_m(),
          s.pseudorange_variance_m2(),
          s.range_rate_mps(),
          s.range_rate_variance_m2ps2(),
          s.cn0_dbhz(),
          s.sat_position_ecef_m().x(),
          s.sat_position_ecef_m().y(),
          s.sat_position_ecef_m().z(),
          s.sat_velocity_ecef_mps().x(),
          s.sat_velocity_ecef_mps().y(),
          s.sat_velocity_ecef_mps().z(),
          s.sat_clock_bias_m(),
          s.sat_clock_drift_mps(),
          s.sat_range_variance_m2(),
          s.group_delay_m(),
          s.ionosphere_m(),
          s.troposphere_m(),
          s.elevation_deg(),
          s.azimuth_deg(),
          s.used_in_fix() ? 1.0 : 0.0};
}

// nav_<publisher>.csv in fusion::runlog's format: what the NavState carries, NaN for what it does
// not (a covariance of another size).
std::vector<double> row(const msg::NavState& m) {
  const uint32_t n = m.state_dim();
  const bool square = m.covariance().size() == std::size_t(n) * n;
  auto sd = [&](uint32_t i) {
    return i < n && square ? std::sqrt(m.covariance()[i * n + i]) : NAN;
  };
  runlog::NavRecord r;
  r.lat_deg = m.lat_deg();
  r.lon_deg = m.lon_deg();
  r.alt_m = m.alt_m();
  r.vel_ned_mps =
      nav::Vec3(m.velocity_ned_mps().x(), m.velocity_ned_mps().y(), m.velocity_ned_mps().z());
  r.qw = m.q_nb().w();
  r.qx = m.q_nb().x();
  r.qy = m.q_nb().y();
  r.qz = m.q_nb().z();
  constexpr uint32_t kNav = nav::error_state::kNavStates;
  for (uint32_t i = 0; i < kNav; ++i)
    r.std(i) = sd(i);
  if (square && n >= kNav)
    for (uint32_t i = 0; i < kNav; ++i)
      for (uint32_t j = 0; j < kNav; ++j)
        r.cov(i, j) = m.covariance()[i * n + j];
  r.gyro_bias_radps =
      nav::Vec3(m.gyro_bias_radps().x(), m.gyro_bias_radps().y(), m.gyro_bias_radps().z());
  r.accel_bias_mps2 =
      nav::Vec3(m.accel_bias_mps2().x(), m.accel_bias_mps2().y(), m.accel_bias_mps2().z());
  for (uint32_t i = 0; i < 3; ++i) {
    r.std_gyro_bias_radps(i) = sd(nav::error_state::kGyroBias + i);
    r.std_accel_bias_mps2(i) = sd(nav::error_state::kAccelBias + i);
  }
  return runlog::navValues(r);
}
const std::vector<std::string> kHeadingCols = {"heading_rad", "std_heading_rad", "roll_rad",
                                               "pitch_rad", "std_tilt_rad"};
std::vector<double> row(const msg::Heading& m) {
  return {m.heading_rad(), std::sqrt(m.heading_variance_rad2()), m.roll_rad(), m.pitch_rad(),
          std::sqrt(m.tilt_variance_rad2())};
}
std::vector<double> row(const msg::FilterHealth& m) {
  runlog::HealthRecord r;
  r.status = m.status();
  r.nis = m.nis();
  r.nis_dof = static_cast<int>(m.nis_dof());
  r.last_accepted = m.last_accepted();
  r.accepted = static_cast<int64_t>(m.accepted());
  r.rejected = static_cast<int64_t>(m.rejected());
  r.isolated = static_cast<int64_t>(m.isolated());
  r.cpu_s = m.cpu_s();
  return runlog::healthValues(r);
}

namespace {
msg::Vector3 v3(double x, double y, double z) {
  msg::Vector3 v;
  v.x(x);
  v.y(y);
  v.z(z);
  return v;
}
uint8_t small(double x) {
  return std::isfinite(x) && x >= 0 && x <= 255 ? static_cast<uint8_t>(x) : 0;
}
}  // namespace

void fromRow(int64_t t_ns, const std::vector<double>& v, msg::Imu* m) {
  m->header().stamp_ns(t_ns);
  m->header().frame_id("body");
  m->angular_rate_radps(v3(v[0], v[1], v[2]));
  m->specific_force_mps2(v3(v[3], v[4], v[5]));
  m->temperature_c(v[6]);
}

void fromRow(int64_t t_ns, const std::vector<double>& v, msg::MagneticField* m) {
  m->header().stamp_ns(t_ns);
  m->header().frame_id("body");
  m->field_uT(v3(v[0], v[1], v[2]));
}

void fromRow(int64_t t_ns, const std::vector<double>& v, msg::GnssFix* m) {
  m->header().stamp_ns(t_ns);
  m->header().frame_id("ned");
  m->lat_deg(v[0]);
  m->lon_deg(v[1]);
  m->alt_m(v[2]);
  m->velocity_ned_mps(v3(v[3], v[4], v[5]));
  std::array<double, 9> p{}, q{};
  for (int i = 0; i < 3; ++i) {
    p[static_cast<std::size_t>(4 * i)] =
        v[static_cast<std::size_t>(6 + i)] * v[static_cast<std::size_t>(6 + i)];
    q[static_cast<std::size_t>(4 * i)] =
        v[static_cast<std::size_t>(9 + i)] * v[static_cast<std::size_t>(9 + i)];
  }
  m->position_covariance_ned(p);
  m->velocity_covariance_ned(q);
  m->fix_type(small(v[12]));
  m->num_sats(small(v[13]));
}

void fromRow(int64_t t_ns, const std::vector<double>& v, msg::NavState* m) {
  namespace es = nav::error_state;
  constexpr std::size_t kNav = es::kNavStates, kN = nav::InsEkf::N;
  m->header().stamp_ns(t_ns);
  m->header().frame_id("ned");
  m->status(0);
  m->lat_deg(v[0]);
  m->lon_deg(v[1]);
  m->alt_m(v[2]);
  m->velocity_ned_mps(v3(v[3], v[4], v[5]));
  msg::Quaternion q;
  q.w(v[6]);
  q.x(v[7]);
  q.y(v[8]);
  q.z(v[9]);
  m->q_nb(q);
  std::size_t k = 10 + kNav;  // after the sigmas: the 9 x 9 upper triangle
  std::vector<double> P(kN * kN, 0.0);
  for (std::size_t i = 0; i < kNav; ++i)
    for (std::size_t j = i; j < kNav; ++j, ++k)
      P[i * kN + j] = P[j * kN + i] = v[k];
  m->gyro_bias_radps(v3(v[k], v[k + 1], v[k + 2]));
  m->accel_bias_mps2(v3(v[k + 3], v[k + 4], v[k + 5]));
  for (std::size_t i = 0; i < 3; ++i) {
    const double sg = v[k + 6 + i], sa = v[k + 9 + i];
    P[(es::kGyroBias + i) * kN + es::kGyroBias + i] = sg * sg;
    P[(es::kAccelBias + i) * kN + es::kAccelBias + i] = sa * sa;
  }
  m->state_dim(static_cast<uint32_t>(kN));
  m->covariance(P);
}

void fromRow(int64_t t_ns, const std::vector<double>& v, msg::Heading* m) {
  m->header().stamp_ns(t_ns);
  m->header().frame_id("ned");
  m->heading_rad(v[0]);
  m->heading_variance_rad2(v[1] * v[1]);
  m->roll_rad(v[2]);
  m->pitch_rad(v[3]);
  m->tilt_variance_rad2(v[4] * v[4]);
}

}  // namespace fusion::components::logrows
