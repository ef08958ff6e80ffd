#include "fusion/runlog/truth.hpp"

#include <algorithm>
#include <stdexcept>

namespace fusion::runlog {

const std::vector<std::string>& truthColumns() {
  static const std::vector<std::string> c = {"lat_deg",
                                             "lon_deg",
                                             "alt_m",
                                             "vel_n_mps",
                                             "vel_e_mps",
                                             "vel_d_mps",
                                             "qw",
                                             "qx",
                                             "qy",
                                             "qz",
                                             "roll_rad",
                                             "pitch_rad",
                                             "yaw_rad",
                                             "gyro_bias_x_radps",
                                             "gyro_bias_y_radps",
                                             "gyro_bias_z_radps",
                                             "accel_bias_x_mps2",
                                             "accel_bias_y_mps2",
                                             "accel_bias_z_mps2"};
  return c;
}

TruthWriter::TruthWriter(const std::string& path) : csv_(path, truthColumns()) {}

std::vector<double> truthValues(const TruthRecord& r) {
  return {r.pos.lat_rad * nav::kRadToDeg,
          r.pos.lon_rad * nav::kRadToDeg,
          r.pos.h_m,
          r.vel_ned_mps.x(),
          r.vel_ned_mps.y(),
          r.vel_ned_mps.z(),
          r.q_nb.w(),
          r.q_nb.x(),
          r.q_nb.y(),
          r.q_nb.z(),
          r.euler.roll,
          r.euler.pitch,
          r.euler.yaw,
          r.gyro_bias_radps.x(),
          r.gyro_bias_radps.y(),
          r.gyro_bias_radps.z(),
          r.accel_bias_mps2.x(),
          r.accel_bias_mps2.y(),
          r.accel_bias_mps2.z()};
}

void TruthWriter::write(const TruthRecord& r) {
  csv_.write(r.t_ns, truthValues(r));
}

std::vector<TruthRecord> readTruth(const std::string& path) {
  sensorlog::CsvReader r(
      path, std::vector<std::string>(truthColumns().begin(), truthColumns().begin() + 10));
  std::vector<TruthRecord> out;
  sensorlog::Row row;
  while (r.next(row)) {
    const auto& v = row.values;
    TruthRecord t;
    t.t_ns = row.t_ns;
    t.pos = nav::wgs84::fromDegrees(v[0], v[1], v[2]);
    t.vel_ned_mps = nav::Vec3(v[3], v[4], v[5]);
    t.q_nb = nav::Quat(v[6], v[7], v[8], v[9]).normalized();
    out.push_back(t);
  }
  if (out.size() < 2) throw std::runtime_error(path + ": fewer than two truth samples");
  return out;
}

bool truthAt(const std::vector<TruthRecord>& tr, int64_t t, TruthRecord* out) {
  auto it = std::lower_bound(tr.begin(), tr.end(), t,
                             [](const TruthRecord& a, int64_t x) { return a.t_ns < x; });
  if (it == tr.end()) return false;
  if (it->t_ns == t) {
    *out = *it;
    return true;
  }
  if (it == tr.begin()) return false;
  const TruthRecord& b = *it;
  const TruthRecord& a = *(it - 1);
  const double f = static_cast<double>(t - a.t_ns) / static_cast<double>(b.t_ns - a.t_ns);
  out->t_ns = t;
  out->pos = {a.pos.lat_rad + f * (b.pos.lat_rad - a.pos.lat_rad),
              a.pos.lon_rad + f * (b.pos.lon_rad - a.pos.lon_rad),
              a.pos.h_m + f * (b.pos.h_m - a.pos.h_m)};
  out->vel_ned_mps = a.vel_ned_mps + f * (b.vel_ned_mps - a.vel_ned_mps);
  out->q_nb = a.q_nb.slerp(f, b.q_nb);
  return true;
}

}  // namespace fusion::runlog
