#pragma once
// health_<publisher>.csv: one row per FilterHealth sample a filter published (the recorder).
// Columns, after t_ns:
//
//   status          0 ok, 1 degraded, 2 failed (FilterHealth.status)
//   nis nis_dof     the last measurement's normalized innovation squared and its degrees of
//                   freedom
//   last_accepted   1 when that measurement was fused, 0 when it was refused
//   accepted rejected isolated   running counts of measurements fused, refused by the gate, and
//                   (the master) local estimates isolated
//   cpu_s           CPU time the component's callbacks used so far, s (thread time: the one
//                   column that differs between two runs of the same data)
//
// Numbers are written exactly (shortest round trip, fusion::sensorlog).
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "fusion/sensorlog/csv.hpp"

namespace fusion::runlog {

struct HealthRecord {
  int64_t t_ns = 0;
  int status = 0;
  double nis = 0;
  int nis_dof = 0;
  bool last_accepted = false;
  int64_t accepted = 0, rejected = 0, isolated = 0;
  double cpu_s = 0;
};

/// The columns after t_ns, in file order, and a record's values in that order (for a writer of
/// one's own, such as the recorder's).
const std::vector<std::string>& healthColumns();
std::vector<double> healthValues(const HealthRecord& r);

class HealthWriter {
 public:
  explicit HealthWriter(const std::string& path);
  void write(const HealthRecord& r);
  long rows() const { return csv_.rows(); }

 private:
  sensorlog::CsvWriter csv_;
};

/// Streams a health file. Throws sensorlog::LogFormatError for a malformed one (a missing column
/// named, a bad number, time going backwards). cpu_s is optional (NaN when missing).
class HealthReader {
 public:
  explicit HealthReader(const std::string& path);
  bool next(HealthRecord& r);

 private:
  sensorlog::CsvReader csv_;
  sensorlog::Row row_;
};

/// Every row of a health file, and its last row (none for a file of only a header).
std::vector<HealthRecord> readHealth(const std::string& path);
std::optional<HealthRecord> lastHealth(const std::string& path);

}  // namespace fusion::runlog
