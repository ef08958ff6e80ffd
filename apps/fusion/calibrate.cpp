#include "calibrate.hpp"

#include "gnuplot.hpp"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <iomanip>
#include <sstream>
#include <stdexcept>

#include "fusion/nav/gnss_timing.hpp"
#include "fusion/nav/wgs84.hpp"
#include "fusion/sensorlog/csv.hpp"
#include "fusion/sensors/allan.hpp"
#include "fusion/sensors/calibration.hpp"

namespace fusion::app {

namespace fs = std::filesystem;
using sensorlog::CsvReader;
using sensorlog::Row;
using sensors::Mat3;
using sensors::Vec3;

namespace {

constexpr double kDeg = M_PI / 180;

struct Window {
  int64_t start = 0, end = 0;
  Vec3 truth;
};

std::vector<Window> readTable(const fs::path& p) {
  if (!fs::exists(p))
    throw std::runtime_error(p.string() +
                             ": missing (t_ns, end_ns, x, y, z: the true value in each window)");
  CsvReader r(p.string(), {"end_ns", "x", "y", "z"});
  std::vector<Window> w;
  Row row;
  while (r.next(row)) {
    if (!(row.values[0] > static_cast<double>(row.t_ns)))
      throw std::runtime_error(p.string() + ": a window ends before it starts (t_ns " +
                               std::to_string(row.t_ns) + ")");
    w.push_back({row.t_ns, static_cast<int64_t>(row.values[0]),
                 Vec3(row.values[1], row.values[2], row.values[3])});
  }
  if (w.empty()) throw std::runtime_error(p.string() + ": no windows");
  return w;
}

std::string list(const Vec3& v, double scale, int precision = 6) {
  std::ostringstream os;
  os << std::setprecision(precision) << '[' << v.x() * scale << ", " << v.y() * scale << ", "
     << v.z() * scale << ']';
  return os.str();
}

// The driver's parameters for S: scale factor errors (ppm) and misalignments (mrad), xy xz yx
// yz zx zy, and their standard deviations.
std::string sfPpm(const Mat3& S, bool minus_one) {
  return list(S.diagonal() - (minus_one ? Vec3::Ones() : Vec3::Zero()), 1e6);
}
std::string misMrad(const Mat3& S) {
  std::ostringstream os;
  os << std::setprecision(6) << '[' << S(0, 1) * 1e3 << ", " << S(0, 2) * 1e3 << ", "
     << S(1, 0) * 1e3 << ", " << S(1, 2) * 1e3 << ", " << S(2, 0) * 1e3 << ", " << S(2, 1) * 1e3
     << ']';
  return os.str();
}

std::string stamp() {
  const std::time_t t = std::time(nullptr);
  char buf[32];
  std::strftime(buf, sizeof buf, "%Y-%m-%dT%H:%M:%SZ", std::gmtime(&t));
  return buf;
}

void writeFile(const std::string& out, const std::string& text) {
  std::ofstream f(out);
  if (!f) throw std::runtime_error(out + ": cannot write");
  f << text;
}

}  // namespace

std::string calibrate(const CalibrateOptions& o) {
  const fs::path dir(o.log_dir);
  if (!fs::is_directory(dir)) throw std::runtime_error(o.log_dir + ": not a log folder");
  std::ostringstream y, summary;
  y << std::setprecision(8);
  if (o.kind == "gyro" || o.kind == "accel") {
    const bool gyro = o.kind == "gyro";
    const std::string p = gyro ? "gyro" : "accel", u = gyro ? "dps" : "mps2";
    const double to_unit = gyro ? 1 / kDeg : 1.0;  // SI -> the driver parameters' unit
    const auto windows = readTable(dir / "table.csv");
    const std::string c = gyro ? "gyro_" : "accel_", su = gyro ? "_radps" : "_mps2";
    CsvReader r((dir / "imu.csv").string(), {c + "x" + su, c + "y" + su, c + "z" + su},
                {"temperature_c"});
    if (o.temperature && !r.has("temperature_c"))
      throw std::runtime_error((dir / "imu.csv").string() +
                               ": --temperature needs a temperature_c column");
    sensors::TriadSamples in;
    Row row;
    std::size_t w = 0;
    while (r.next(row)) {
      while (w < windows.size() && row.t_ns >= windows[w].end)
        ++w;
      if (w == windows.size()) break;
      if (row.t_ns < windows[w].start) continue;
      in.raw.emplace_back(row.values[0], row.values[1], row.values[2]);
      in.truth.push_back(windows[w].truth);
      if (o.temperature) in.temperature_c.push_back(row.values[3]);
    }
    sensors::TriadFit f;
    std::string why;
    if (sensors::fitTriad(in, o.temperature, o.reference_temperature_c, &f, &why) !=
        estimation::Status::kOk)
      throw std::runtime_error("calibrate " + o.kind + " " + o.log_dir + ": " + why);
    y << "# fusion calibrate " << o.kind << ' ' << o.log_dir << " (" << stamp()
      << "): " << f.samples << " samples in " << windows.size() << " windows.\n"
      << "# The " << (gyro ? "gyro" : "accelerometer")
      << " calibration block of the imu driver: give this file as its calibration_file.\n"
      << "# calibrated = S raw - bias - a_T (T - T_ref), S = I + scale factor errors + "
         "misalignments.\n";
    y << p << "_bias_" << u << ": " << list(f.bias, to_unit) << '\n'
      << p << "_scale_factor_error_ppm: " << sfPpm(f.S, true) << '\n'
      << p << "_misalignment_mrad: " << misMrad(f.S) << '\n';
    if (o.temperature)
      y << p << "_temperature_coefficient_" << u
        << "_per_c: " << list(f.temperature_coefficient, to_unit) << '\n'
        << p << "_reference_temperature_c: " << o.reference_temperature_c << '\n';
    y << "report:  # 1-sigma of every parameter (from the residuals), residual statistics\n"
      << "  samples: " << f.samples << '\n'
      << "  std:\n"
      << "    " << p << "_bias_" << u << ": " << list(f.bias_std, to_unit) << '\n'
      << "    " << p << "_scale_factor_error_ppm: " << sfPpm(f.S_std, false) << '\n'
      << "    " << p << "_misalignment_mrad: " << misMrad(f.S_std) << '\n';
    if (o.temperature)
      y << "    " << p << "_temperature_coefficient_" << u
        << "_per_c: " << list(f.temperature_coefficient_std, to_unit) << '\n';
    y << "  residual_rms_" << u << ": " << list(f.residual_rms, to_unit) << '\n'
      << "  residual_max_" << u << ": " << list(f.residual_max, to_unit) << '\n';
    summary << o.kind << ": " << f.samples << " samples in " << windows.size() << " windows\n"
            << "  bias " << list(f.bias, to_unit) << " +- " << list(f.bias_std, to_unit) << ' '
            << (gyro ? "deg/s" : "m/s^2") << "\n  scale factor error " << sfPpm(f.S, true) << " +- "
            << sfPpm(f.S_std, false) << " ppm\n  misalignment " << misMrad(f.S) << " +- "
            << misMrad(f.S_std) << " mrad\n  residual rms " << list(f.residual_rms, to_unit)
            << '\n';
  } else if (o.kind == "mag") {
    CsvReader r((dir / "mag.csv").string(), {"mag_x_uT", "mag_y_uT", "mag_z_uT"});
    std::vector<Vec3> m;
    Row row;
    double mean_norm = 0;
    while (r.next(row)) {
      m.emplace_back(row.values[0], row.values[1], row.values[2]);
      mean_norm += m.back().norm();
    }
    if (!m.empty()) mean_norm /= static_cast<double>(m.size());
    const double field = o.field_uT > 0 ? o.field_uT : mean_norm;
    sensors::EllipsoidFit f;
    std::string why;
    if (sensors::fitEllipsoid(m, field, &f, &why) != estimation::Status::kOk)
      throw std::runtime_error("calibrate mag " + o.log_dir + ": " + why);
    y << "# fusion calibrate mag " << o.log_dir << " (" << stamp() << "): " << f.samples
      << " samples onto |B| = " << field << " uT"
      << (o.field_uT > 0 ? "" : " (their mean magnitude: give --field-ut for the local field)")
      << ".\n# The magnetometer driver's iron block: give this file as its calibration_file.\n"
      << "# calibrated = S raw - bias: S the soft iron (symmetric), bias the hard iron after S.\n";
    y << "iron_bias_uT: " << list(f.bias, 1.0) << '\n'
      << "iron_scale_factor_error_ppm: " << sfPpm(f.S, true) << '\n'
      << "iron_misalignment_mrad: " << misMrad(f.S) << '\n'
      << "report:\n  samples: " << f.samples << "\n  field_uT: " << field
      << "\n  coverage: " << f.min_coverage << "  # smallest direction spread (1/3: all)\n"
      << "  std:\n    iron_bias_uT: " << list(f.bias_std, 1.0)
      << "\n    iron_scale_factor_error_ppm: " << sfPpm(f.S_std, false)
      << "\n    iron_misalignment_mrad: " << misMrad(f.S_std)
      << "\n  residual_rms_uT: " << f.residual_rms << "\n  residual_max_uT: " << f.residual_max
      << '\n';
    summary << "mag: " << f.samples << " samples onto " << field << " uT\n  hard iron "
            << list(f.bias, 1.0) << " +- " << list(f.bias_std, 1.0) << " uT\n  residual rms "
            << f.residual_rms << " uT (max " << f.residual_max << ")\n";
  } else {
    throw std::runtime_error("calibrate: unknown sensor '" + o.kind + "' (gyro, accel, mag)");
  }
  writeFile(o.out, y.str());
  summary << "written: " << o.out << '\n';
  return summary.str();
}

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

std::string timing(const std::string& log_dir, const std::string& imu_file,
                   const std::string& gnss_file, bool* ok, double min_speed_mps) {
  const fs::path dir(log_dir);
  std::vector<nav::TimingImuSample> imu;
  {
    CsvReader r((dir / imu_file).string(), {"gyro_x_radps", "gyro_y_radps", "gyro_z_radps",
                                            "accel_x_mps2", "accel_y_mps2", "accel_z_mps2"});
    Row row;
    while (r.next(row)) {
      if (!imu.empty() && row.t_ns == imu.back().t_ns) continue;  // a repeated stamp
      imu.push_back({row.t_ns, Vec3(row.values[0], row.values[1], row.values[2]),
                     Vec3(row.values[3], row.values[4], row.values[5])});
    }
  }
  std::vector<nav::TimingFix> fixes;
  {
    CsvReader r((dir / gnss_file).string(),
                {"lat_deg", "lon_deg", "alt_m", "vel_n_mps", "vel_e_mps", "vel_d_mps"});
    Row row;
    nav::wgs84::Geodetic origin{};
    while (r.next(row)) {
      const nav::wgs84::Geodetic g =
          nav::wgs84::fromDegrees(row.values[0], row.values[1], row.values[2]);
      if (!std::isfinite(g.lat_rad) || !std::isfinite(g.lon_rad) || !std::isfinite(g.h_m)) continue;
      if (!fixes.empty() && row.t_ns == fixes.back().t_ns) continue;
      if (fixes.empty()) origin = g;
      fixes.push_back({row.t_ns, nav::wgs84::geodeticToNed(g, origin),
                       Vec3(row.values[3], row.values[4], row.values[5])});
    }
  }
  nav::GnssTimingConfig config;
  config.min_speed_mps = min_speed_mps;
  const nav::GnssTimingResult t = nav::estimateGnssTiming(imu, fixes, config);
  std::ostringstream o;
  o << std::fixed;
  o << "timing of " << log_dir << ": " << imu.size() << " IMU samples (" << imu_file << "), "
    << fixes.size() << " fixes (" << gnss_file << "), shifts searched within +-"
    << std::setprecision(2) << config.search_s << " s, fixes from " << std::setprecision(1)
    << config.min_speed_mps << " m/s\n";
  const nav::TimingFit& v = t.velocity_lag;
  if (v.valid) {
    o << std::setprecision(3) << "  GNSS velocity lags its positions by " << v.lag_s
      << " s: the velocity against the positions' differences " << std::setprecision(3)
      << v.rms_at_zero << " -> " << v.rms_at_lag << " m/s RMS over " << v.samples
      << " differences\n    set in the ins_filter: gnss_velocity_delay_s: " << std::setprecision(3)
      << std::max(0.0, v.lag_s)
      << (v.lag_s < 0 ? "  (the velocity leads its positions: not compensated, check the "
                        "receiver's stamps)"
                      : "")
      << "\n";
  } else {
    o << "  GNSS velocity lag: not determined: " << v.why << "\n";
  }
  const nav::TimingFit& m = t.imu_offset;
  if (m.valid) {
    const double deg = 180.0 / nav::kPi;
    const bool none = std::abs(m.lag_s) < 0.5 * config.step_s;
    o << std::setprecision(3) << "  IMU stamps are " << std::abs(m.lag_s) << " s "
      << (none           ? "off (within the search step)"
          : m.lag_s >= 0 ? "late"
                         : "early")
      << " against the GNSS positions: the course change against the gyro about the vertical "
      << std::setprecision(3) << m.rms_at_zero * deg << " -> " << m.rms_at_lag * deg
      << " deg RMS over " << m.samples << " differences (" << std::setprecision(0)
      << t.turn_used_rad * deg << " deg of turns); gyro about the vertical: bias "
      << std::setprecision(4) << t.gyro_vertical_bias_radps * deg << " deg/s, scale "
      << std::setprecision(4) << t.gyro_vertical_scale << "\n";
    if (none)
      o << "    nothing to change\n";
    else
      o << "    add " << std::setprecision(3) << -m.lag_s
        << " s to the imu driver's time_offset_s (or " << m.lag_s << " s to the gnss driver's)\n";
  } else {
    o << "  IMU offset: not determined: " << m.why << "\n";
  }
  *ok = v.valid && m.valid;
  return o.str();
}

}  // namespace fusion::app
