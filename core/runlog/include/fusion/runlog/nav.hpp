#pragma once
// nav_<estimator>.csv: one row per published estimate (the recorder, from NavState) or per
// smoothed output time (`fusion smooth`, nav_<estimator>_smoothed.csv). Columns, after t_ns:
//
//   lat_deg lon_deg alt_m                    WGS-84 position
//   vel_n_mps vel_e_mps vel_d_mps            NED velocity
//   qw qx qy qz                              attitude, body to NED
//   std_n_m std_e_m std_d_m                  sigma of the position error, NED
//   std_vn_mps std_ve_mps std_vd_mps         sigma of the velocity error
//   std_att_n_rad std_att_e_rad std_att_d_rad sigma of the attitude error (rotation vector, NED)
//   cov_I_J, 0 <= I <= J < 9                 the upper triangle of the 9x9 covariance of the
//                                            position (m), velocity (m/s), attitude (rad) errors,
//                                            in the order of nav::error_state
//   gyro_bias_{x,y,z}_radps accel_bias_{x,y,z}_mps2                      estimated biases (body)
//   std_gyro_bias_{x,y,z}_radps std_accel_bias_{x,y,z}_mps2              and their sigmas
//
// A value not published (a "no estimate" marker, a covariance of another size) is NaN. Numbers
// are written exactly (shortest round trip) and byte-stable (fusion::sensorlog).
#include <Eigen/Core>
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "fusion/nav/federated.hpp"
#include "fusion/nav/rotation.hpp"
#include "fusion/sensorlog/csv.hpp"

namespace fusion::runlog {

struct NavRecord {
  int64_t t_ns = 0;
  double lat_deg = 0, lon_deg = 0, alt_m = 0;
  nav::Vec3 vel_ned_mps = nav::Vec3::Zero();
  double qw = 1, qx = 0, qy = 0, qz = 0;  // as published: not normalized here
  Eigen::Matrix<double, 9, 1> std = Eigen::Matrix<double, 9, 1>::Constant(NAN);
  Eigen::Matrix<double, 9, 9> cov = Eigen::Matrix<double, 9, 9>::Constant(NAN);  // symmetric
  nav::Vec3 gyro_bias_radps = nav::Vec3::Constant(NAN), accel_bias_mps2 = nav::Vec3::Constant(NAN);
  nav::Vec3 std_gyro_bias_radps = nav::Vec3::Constant(NAN);
  nav::Vec3 std_accel_bias_mps2 = nav::Vec3::Constant(NAN);

  nav::Quat attitude() const { return nav::Quat(qw, qx, qy, qz).normalized(); }
};

/// The record of a 15-state estimate: sigmas and covariance from its P.
NavRecord navRecord(const nav::NavEstimate& e);

/// The columns after t_ns, in file order, and a record's values in that order (for a writer of
/// one's own, e.g. the recorder's, which counts rows out of order instead of throwing).
const std::vector<std::string>& navColumns();
std::vector<double> navValues(const NavRecord& r);

class NavWriter {
 public:
  /// Creates (truncates) the file with the header. Throws std::runtime_error naming the file.
  explicit NavWriter(const std::string& path);
  /// Time must not go backwards (std::invalid_argument naming the file).
  void write(const NavRecord& r);
  void flush() { csv_.flush(); }
  long rows() const { return csv_.rows(); }

 private:
  sensorlog::CsvWriter csv_;
};

/// Which columns a reader requires; the others are optional (NaN when the file lacks them).
enum class NavNeeds {
  kPose,          // lat_deg, lon_deg, alt_m, qw..qz: a trajectory
  kPoseVelocity,  // and vel_{n,e,d}_mps
  kScoring,       // and the covariance cov_I_J: what NEES needs
  kAll,           // every column up to the covariance, sigmas included (what the writers write)
};

/// Streams a nav file. Throws sensorlog::LogFormatError with the file and line of a bad row, a
/// missing required column (named) or time going backwards.
class NavReader {
 public:
  explicit NavReader(const std::string& path, NavNeeds needs = NavNeeds::kAll);
  bool next(NavRecord& r);
  const std::string& path() const { return csv_.path(); }
  long line() const { return line_; }

 private:
  sensorlog::CsvReader csv_;
  sensorlog::Row row_;
  std::vector<std::size_t> required_, optional_;  // indices into navColumns()
  std::vector<double> v_;                         // a row in navColumns() order
  long line_ = 0;
};

}  // namespace fusion::runlog
