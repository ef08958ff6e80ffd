#pragma once
// smoother_<estimator>.bin: the forward filter's records for the RTS smoother (an ins_filter's
// smoother_file; `fusion smooth` reads them and writes nav_<estimator>_smoothed.csv). A binary
// file: the magic line "fusion-rts-records 1\n", then per record (nav::SmootherRecord) one
// flag byte (1: an output epoch), the prior and the posterior estimate, each as int64 t_ns,
// 16 doubles (lat_rad lon_rad h_m, v_n xyz, q_nb wxyz, gyro bias xyz rad/s, accel bias xyz
// m/s^2) and the upper triangle of the 15x15 P row by row, then the 15x15 transition Phi in
// column-major order. Numbers in the host's byte order (little-endian on every target we build
// for): exact, and the same records always give the same bytes.
#include <fstream>
#include <iosfwd>
#include <string>
#include <vector>

#include "fusion/nav/ins_smoother.hpp"

namespace fusion::runlog {

inline constexpr const char* kSmootherMagic = "fusion-rts-records 1\n";

/// The format on any stream (the file functions below use these).
void writeSmootherHeader(std::ostream& out);
void writeSmootherRecord(std::ostream& out, const nav::SmootherRecord& r);
/// Throws std::runtime_error naming `name` for a stream that is not a record file or is cut short.
std::vector<nav::SmootherRecord> readSmootherRecords(std::istream& in, const std::string& name);

class SmootherWriter {
 public:
  /// Creates (truncates) the file, its folder too, and writes the magic line. Throws
  /// std::runtime_error naming the file when it cannot be written.
  explicit SmootherWriter(const std::string& path);
  void write(const nav::SmootherRecord& r);
  void flush() { out_.flush(); }

 private:
  std::string path_;
  std::ofstream out_;
};

/// Every record of a file (std::runtime_error naming it: cannot open, foreign, cut short).
std::vector<nav::SmootherRecord> readSmootherRecords(const std::string& path);

}  // namespace fusion::runlog
