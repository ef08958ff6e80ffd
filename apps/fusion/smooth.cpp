#include "smooth.hpp"

#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <stdexcept>

#include "fusion/nav/ins_smoother.hpp"
#include "fusion/nav/rotation.hpp"

namespace fusion::app {

namespace fs = std::filesystem;

namespace {

void writeNav(const fs::path& p, const std::vector<nav::NavEstimate>& est,
              const std::vector<nav::SmootherRecord>& rec) {
  std::ofstream f(p);
  if (!f) throw std::runtime_error(p.string() + ": cannot write");
  f << "t_ns,lat_deg,lon_deg,alt_m,vel_n_mps,vel_e_mps,vel_d_mps,qw,qx,qy,qz,std_n_m,std_e_m,"
       "std_d_m,std_vn_mps,std_ve_mps,std_vd_mps,std_att_n_rad,std_att_e_rad,std_att_d_rad";
  for (int i = 0; i < 9; ++i)
    for (int j = i; j < 9; ++j)
      f << ",cov_" << i << '_' << j;
  f << ",gyro_bias_x_radps,gyro_bias_y_radps,gyro_bias_z_radps,accel_bias_x_mps2,"
       "accel_bias_y_mps2,accel_bias_z_mps2,std_gyro_bias_x_radps,std_gyro_bias_y_radps,"
       "std_gyro_bias_z_radps,std_accel_bias_x_mps2,std_accel_bias_y_mps2,std_accel_bias_z_mps2\n";
  f.precision(15);
  int64_t last = INT64_MIN;
  for (std::size_t k = 0; k < est.size(); ++k) {
    if (!rec[k].output || est[k].t_ns == last) continue;
    last = est[k].t_ns;
    const auto& e = est[k];
    f << e.t_ns << ',' << e.s.pos.lat_rad * nav::kRadToDeg << ','
      << e.s.pos.lon_rad * nav::kRadToDeg << ',' << e.s.pos.h_m << ',' << e.s.v_n.x() << ','
      << e.s.v_n.y() << ',' << e.s.v_n.z() << ',' << e.s.q_nb.w() << ',' << e.s.q_nb.x() << ','
      << e.s.q_nb.y() << ',' << e.s.q_nb.z();
    for (int i = 0; i < 9; ++i)
      f << ',' << std::sqrt(e.P(i, i));
    for (int i = 0; i < 9; ++i)
      for (int j = i; j < 9; ++j)
        f << ',' << e.P(i, j);
    for (double v : {e.bg.x(), e.bg.y(), e.bg.z(), e.ba.x(), e.ba.y(), e.ba.z()})
      f << ',' << v;
    for (int i = 9; i < 15; ++i)
      f << ',' << std::sqrt(e.P(i, i));
    f << '\n';
  }
}

}  // namespace

std::string smoothRun(const std::string& run_dir) {
  const fs::path dir(run_dir);
  if (!fs::is_directory(dir)) throw std::runtime_error(run_dir + ": not a run folder");
  std::ostringstream s;
  int n = 0;
  for (const auto& e : fs::directory_iterator(dir)) {
    const std::string fn = e.path().filename().string();
    if (fn.rfind("smoother_", 0) != 0 || e.path().extension() != ".bin") continue;
    const std::string name = fn.substr(9, fn.size() - 13);
    std::ifstream in(e.path(), std::ios::binary);
    const auto rec = nav::readRecords(in, e.path().string());
    std::vector<nav::NavEstimate> out;
    if (nav::smooth(rec, &out) != estimation::Status::kOk)
      throw std::runtime_error(e.path().string() +
                               ": a prior covariance is not positive definite (corrupt records)");
    const fs::path csv = dir / ("nav_" + name + "_smoothed.csv");
    writeNav(csv, out, rec);
    s << name << ": " << rec.size() << " records smoothed -> " << csv.string() << '\n';
    ++n;
  }
  if (n == 0)
    throw std::runtime_error(run_dir +
                             ": no smoother_<estimator>.bin (give an ins_filter smoother_file: "
                             "<run folder>/smoother_<name>.bin)");
  return s.str();
}

}  // namespace fusion::app
