#include "calibrate.hpp"

#include "parameter_file.hpp"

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

}  // namespace fusion::app
