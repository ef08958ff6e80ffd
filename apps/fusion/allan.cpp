// `fusion allan LOG`: the noise parameters of a static IMU log by Allan variance, as a
// noise_file for the ins_filter, with the Allan curves.
#include <cmath>
#include <filesystem>
#include <iomanip>
#include <sstream>
#include <stdexcept>

#include "calibrate.hpp"
#include "fusion/sensorlog/csv.hpp"
#include "fusion/sensors/allan.hpp"
#include "gnuplot.hpp"
#include "parameter_file.hpp"

namespace fusion::app {

namespace fs = std::filesystem;
using sensorlog::CsvReader;
using sensorlog::Row;
constexpr double kDeg = M_PI / 180;

std::string allan(const std::string& log_dir, const std::string& out) {
  const fs::path dir(log_dir);
  CsvReader r((dir / "imu.csv").string(), {"gyro_x_radps", "gyro_y_radps", "gyro_z_radps",
                                           "accel_x_mps2", "accel_y_mps2", "accel_z_mps2"});
  std::vector<std::vector<double>> x(6);
  Row row;
  int64_t first = 0, last = 0;
  while (r.next(row)) {
    if (x[0].empty()) first = row.t_ns;
    last = row.t_ns;
    for (int i = 0; i < 6; ++i)
      x[i].push_back(row.values[i]);
  }
  if (x[0].size() < 1000)
    throw std::runtime_error(log_dir + "/imu.csv: " + std::to_string(x[0].size()) +
                             " samples: an Allan analysis needs a static log of minutes to hours");
  const double dt = static_cast<double>(last - first) * 1e-9 / static_cast<double>(x[0].size() - 1);
  const char* names[6] = {"gyro_x", "gyro_y", "gyro_z", "accel_x", "accel_y", "accel_z"};
  std::vector<std::vector<sensors::AllanPoint>> a(6);
  sensors::NoiseParameters p[6];
  for (int i = 0; i < 6; ++i) {
    a[i] = sensors::allanDeviation(x[i], dt);
    std::string why;
    if (sensors::fitNoise(a[i], &p[i], &why) != estimation::Status::kOk)
      throw std::runtime_error(std::string("allan ") + names[i] + ": " + why);
  }
  {
    std::ofstream f(dir / "allan.csv");
    f << "tau_s,gyro_x_radps,gyro_y_radps,gyro_z_radps,accel_x_mps2,accel_y_mps2,accel_z_mps2\n";
    f << std::setprecision(8);
    for (std::size_t k = 0; k < a[0].size(); ++k) {
      f << a[0][k].tau_s;
      for (int i = 0; i < 6; ++i)
        f << ',' << a[i][k].adev;
      f << '\n';
    }
  }
  auto worst = [&](int from, auto get) {
    double v = 0;
    for (int i = from; i < from + 3; ++i)
      v = std::max(v, get(p[i]));
    return v;
  };
  const double ng = worst(0, [](auto& q) { return q.white_density; });
  const double na = worst(3, [](auto& q) { return q.white_density; });
  const double bg = worst(0, [](auto& q) { return q.instability_sigma; });
  const double ba = worst(3, [](auto& q) { return q.instability_sigma; });
  const double tau = std::max(worst(0, [](auto& q) { return q.instability_tau_s; }),
                              worst(3, [](auto& q) { return q.instability_tau_s; }));
  std::ostringstream y, s;
  y << std::setprecision(6) << "# fusion allan " << log_dir << " (" << stamp()
    << "): " << x[0].size() << " samples at " << 1 / dt << " Hz, "
    << static_cast<double>(last - first) * 1e-9
    << " s.\n# The ins_filter's IMU noise parameters (the largest axis of each sensor).\n"
    << "gyro_noise_density_dps_rthz: " << ng / kDeg << '\n'
    << "accel_noise_density_mps2_rthz: " << na << '\n'
    << "gyro_bias_instability_dps: " << bg / kDeg << '\n'
    << "accel_bias_instability_mps2: " << ba << '\n'
    << "bias_tau_s: " << std::max(tau, 1.0) << '\n'
    << "report:  # per axis: N, Gauss-Markov sigma and tau, B = min adev / 0.664 (datasheet)\n";
  for (int i = 0; i < 6; ++i) {
    const double k = i < 3 ? 1 / kDeg : 1.0;
    y << "  " << names[i] << ": {N: " << p[i].white_density * k
      << ", sigma: " << p[i].instability_sigma * k << ", tau_s: " << p[i].instability_tau_s
      << ", B: " << p[i].bias_instability * k << ", tau_min_s: " << p[i].tau_at_min_s
      << ", fit_error: " << p[i].rms_relative_error << "}\n";
    s << names[i] << ": N " << p[i].white_density * k << (i < 3 ? " deg/s/rtHz" : " m/s^2/rtHz")
      << ", bias instability " << p[i].instability_sigma * k << " (tau " << p[i].instability_tau_s
      << " s), B " << p[i].bias_instability * k << '\n';
  }
  writeFile(out, y.str());
  s << "Allan deviation: " << (dir / "allan.csv").string() << '\n';
  // The log-log plot, when gnuplot is there (fusion report needs it too).
  if (haveGnuplot()) {
    const fs::path gp = dir / "allan.gp", png = dir / "allan.png";
    std::ofstream g(gp);
    g << gnuplotTerminal() << "set output '" << png.string()
      << "'\nset logscale xy\nset grid xtics ytics mxtics mytics\n"
      << "set datafile separator ','\nset key outside right\nset format y '%g'\n"
      << "set xlabel 'cluster time tau (s)'\nset ylabel 'Allan deviation (rad/s, m/s^2)'\n"
      << "set title 'Allan deviation of " << dir.string() << "/imu.csv'\nplot ";
    for (int i = 0; i < 6; ++i)
      g << (i ? ", " : "") << "'" << (dir / "allan.csv").string() << "' using 1:" << i + 2
        << " skip 1 with linespoints pt 7 ps 0.4 title '" << names[i] << "'";
    g << '\n';
    g.close();
    if (runGnuplot(gp, dir / "allan_gnuplot.log")) s << "plot: " << png.string() << '\n';
  } else {
    s << "(no plot: gnuplot is not installed; apt install gnuplot-nox)\n";
  }
  s << "written: " << out << '\n';
  return s.str();
}

}  // namespace fusion::app
