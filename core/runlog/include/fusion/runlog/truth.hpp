#pragma once
// truth.csv of a simulated run (the recorder, from the scenario): the true state at the IMU's
// sample times (every k-th one for the recorder's truth_rate_hz). Columns, after t_ns:
//
//   lat_deg lon_deg alt_m                     WGS-84 position
//   vel_n_mps vel_e_mps vel_d_mps             NED velocity
//   qw qx qy qz                               attitude, body to NED
//   roll_rad pitch_rad yaw_rad                the same attitude as ZYX Euler angles
//   gyro_bias_{x,y,z}_radps accel_bias_{x,y,z}_mps2   the sensors' true biases (body)
//
// readTruth also takes any file with the first ten columns (a reference trajectory in this
// geodetic form). Numbers are written exactly and byte-stable (fusion::sensorlog).
#include <cstdint>
#include <string>
#include <vector>

#include "fusion/nav/rotation.hpp"
#include "fusion/nav/wgs84.hpp"
#include "fusion/sensorlog/csv.hpp"

namespace fusion::runlog {

struct TruthRecord {
  int64_t t_ns = 0;
  nav::wgs84::Geodetic pos;
  nav::Vec3 vel_ned_mps = nav::Vec3::Zero();
  nav::Quat q_nb = nav::Quat::Identity();
  nav::EulerZYX euler;
  nav::Vec3 gyro_bias_radps = nav::Vec3::Zero(), accel_bias_mps2 = nav::Vec3::Zero();
};

/// The columns after t_ns, in file order, and a record's values in that order.
const std::vector<std::string>& truthColumns();
std::vector<double> truthValues(const TruthRecord& r);

class TruthWriter {
 public:
  explicit TruthWriter(const std::string& path);
  void write(const TruthRecord& r);
  long rows() const { return csv_.rows(); }

 private:
  sensorlog::CsvWriter csv_;
};

/// The true position, velocity and attitude of every row (the attitude normalized; Euler angles
/// and biases are not read). Throws sensorlog::LogFormatError for a malformed file and
/// std::runtime_error when it has fewer than two rows.
std::vector<TruthRecord> readTruth(const std::string& path);

/// Truth at t: linear in position and velocity, slerp in attitude between the two rows around
/// it; false outside the rows' span.
bool truthAt(const std::vector<TruthRecord>& truth, int64_t t_ns, TruthRecord* out);

}  // namespace fusion::runlog
