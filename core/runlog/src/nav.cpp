#include "fusion/runlog/nav.hpp"

#include <cmath>

namespace fusion::runlog {

namespace {

namespace es = nav::error_state;
constexpr int kNav = es::kNavStates;            // position, velocity, attitude
constexpr std::size_t kRequired = 10 + 9 + 45;  // up to the covariance

std::vector<std::string> makeColumns() {
  std::vector<std::string> c = {
      "lat_deg",      "lon_deg",    "alt_m",      "vel_n_mps",  "vel_e_mps",     "vel_d_mps",
      "qw",           "qx",         "qy",         "qz",         "std_n_m",       "std_e_m",
      "std_d_m",      "std_vn_mps", "std_ve_mps", "std_vd_mps", "std_att_n_rad", "std_att_e_rad",
      "std_att_d_rad"};
  for (int i = 0; i < kNav; ++i)
    for (int j = i; j < kNav; ++j)
      c.push_back("cov_" + std::to_string(i) + "_" + std::to_string(j));
  for (const char* n : {"gyro_bias_x_radps", "gyro_bias_y_radps", "gyro_bias_z_radps",
                        "accel_bias_x_mps2", "accel_bias_y_mps2", "accel_bias_z_mps2",
                        "std_gyro_bias_x_radps", "std_gyro_bias_y_radps", "std_gyro_bias_z_radps",
                        "std_accel_bias_x_mps2", "std_accel_bias_y_mps2", "std_accel_bias_z_mps2"})
    c.push_back(n);
  return c;
}

}  // namespace

const std::vector<std::string>& navColumns() {
  static const std::vector<std::string> c = makeColumns();
  return c;
}

NavRecord navRecord(const nav::NavEstimate& e) {
  NavRecord r;
  r.t_ns = e.t_ns;
  r.lat_deg = e.s.pos.lat_rad * nav::kRadToDeg;
  r.lon_deg = e.s.pos.lon_rad * nav::kRadToDeg;
  r.alt_m = e.s.pos.h_m;
  r.vel_ned_mps = e.s.v_n;
  r.qw = e.s.q_nb.w();
  r.qx = e.s.q_nb.x();
  r.qy = e.s.q_nb.y();
  r.qz = e.s.q_nb.z();
  for (int i = 0; i < kNav; ++i)
    r.std(i) = std::sqrt(e.P(i, i));
  r.cov = e.P.topLeftCorner<kNav, kNav>();
  r.gyro_bias_radps = e.bg;
  r.accel_bias_mps2 = e.ba;
  for (int i = 0; i < 3; ++i) {
    r.std_gyro_bias_radps(i) = std::sqrt(e.P(es::kGyroBias + i, es::kGyroBias + i));
    r.std_accel_bias_mps2(i) = std::sqrt(e.P(es::kAccelBias + i, es::kAccelBias + i));
  }
  return r;
}

NavWriter::NavWriter(const std::string& path) : csv_(path, navColumns()) {}

std::vector<double> navValues(const NavRecord& r) {
  std::vector<double> v = {
      r.lat_deg, r.lon_deg, r.alt_m, r.vel_ned_mps.x(), r.vel_ned_mps.y(), r.vel_ned_mps.z(), r.qw,
      r.qx,      r.qy,      r.qz};
  v.reserve(navColumns().size());
  for (int i = 0; i < kNav; ++i)
    v.push_back(r.std(i));
  for (int i = 0; i < kNav; ++i)
    for (int j = i; j < kNav; ++j)
      v.push_back(r.cov(i, j));
  for (const nav::Vec3* b :
       {&r.gyro_bias_radps, &r.accel_bias_mps2, &r.std_gyro_bias_radps, &r.std_accel_bias_mps2})
    for (int i = 0; i < 3; ++i)
      v.push_back((*b)(i));
  return v;
}

void NavWriter::write(const NavRecord& r) {
  csv_.write(r.t_ns, navValues(r));
}

namespace {

// Column k of navColumns(): is it required for `needs`?
bool required(std::size_t k, NavNeeds needs) {
  const bool pose = k < 3 || (k >= 6 && k < 10);
  const bool velocity = k >= 3 && k < 6;
  const bool sigma = k >= 10 && k < 19;
  const bool covariance = k >= 19 && k < kRequired;
  switch (needs) {
    case NavNeeds::kPose:
      return pose;
    case NavNeeds::kPoseVelocity:
      return pose || velocity;
    case NavNeeds::kScoring:
      return pose || velocity || covariance;
    case NavNeeds::kAll:
      return pose || velocity || sigma || covariance;
  }
  return true;
}

std::vector<std::string> columns(NavNeeds needs, bool want_required) {
  std::vector<std::string> out;
  for (std::size_t k = 0; k < navColumns().size(); ++k)
    if (required(k, needs) == want_required) out.push_back(navColumns()[k]);
  return out;
}

}  // namespace

NavReader::NavReader(const std::string& path, NavNeeds needs)
    : csv_(path, columns(needs, true), columns(needs, false)) {
  for (std::size_t k = 0; k < navColumns().size(); ++k)
    (required(k, needs) ? required_ : optional_).push_back(k);
}

bool NavReader::next(NavRecord& r) {
  if (!csv_.next(row_)) return false;
  line_ = row_.line;
  // The reader's values are the required columns, then the optional ones: back to file order.
  v_.resize(navColumns().size());
  for (std::size_t i = 0; i < required_.size(); ++i)
    v_[required_[i]] = row_.values[i];
  for (std::size_t i = 0; i < optional_.size(); ++i)
    v_[optional_[i]] = row_.values[required_.size() + i];
  const auto& v = v_;
  r.t_ns = row_.t_ns;
  r.lat_deg = v[0];
  r.lon_deg = v[1];
  r.alt_m = v[2];
  r.vel_ned_mps = nav::Vec3(v[3], v[4], v[5]);
  r.qw = v[6];
  r.qx = v[7];
  r.qy = v[8];
  r.qz = v[9];
  std::size_t k = 10;
  for (int i = 0; i < kNav; ++i)
    r.std(i) = v[k++];
  for (int i = 0; i < kNav; ++i)
    for (int j = i; j < kNav; ++j)
      r.cov(i, j) = r.cov(j, i) = v[k++];
  for (nav::Vec3* b :
       {&r.gyro_bias_radps, &r.accel_bias_mps2, &r.std_gyro_bias_radps, &r.std_accel_bias_mps2})
    for (int i = 0; i < 3; ++i)
      (*b)(i) = v[k++];
  return true;
}

}  // namespace fusion::runlog
