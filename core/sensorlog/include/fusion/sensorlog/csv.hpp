#pragma once
// Reading and writing the sensor-log format (docs/formats/sensor-log.md): one CSV file per
// stream, one header line of column names, `.` as decimal point, first column `t_ns` (integer
// nanoseconds, non-decreasing). Extra columns are ignored; optional columns may be missing.
//
// The reader streams (a 1 kHz IMU log of hours stays small in memory) and rejects a malformed
// file with a LogFormatError naming the file, the line and the column:
//   logs/run1/imu.csv:17: column 4 'gyro_x_radps': not a number: 'abc'
// The writer prints every double in its shortest exact form (std::to_chars), so a value read back
// is bit-identical and the same values always give the same bytes.

#include <cstdint>
#include <fstream>
#include <limits>
#include <stdexcept>
#include <string>
#include <vector>

namespace fusion::sensorlog {

class LogFormatError : public std::runtime_error {
 public:
  LogFormatError(const std::string& file, long line, int column, const std::string& column_name,
                 const std::string& message);
  const std::string& file() const { return file_; }
  long line() const { return line_; }     // 1-based; the header is line 1
  int column() const { return column_; }  // 1-based; 0 for the whole line or file

 private:
  std::string file_;
  long line_;
  int column_;
};

struct Row {
  int64_t t_ns = 0;
  std::vector<double> values;  // in the order of the requested columns; NaN for a missing optional
  long line = 0;
};

class CsvReader {
 public:
  /// Opens the file and checks its header: `t_ns` first, every required column present.
  /// Throws LogFormatError (cannot open, empty, missing column, duplicate column).
  CsvReader(std::string path, std::vector<std::string> required,
            std::vector<std::string> optional = {});
  /// The next row; false at the end. Throws LogFormatError for a bad number, a wrong count of
  /// fields, or time going backwards. Empty lines are skipped.
  bool next(Row& row);
  /// Whether an optional column is in the file.
  bool has(const std::string& column) const;
  const std::string& path() const { return path_; }
  const std::vector<std::string>& header() const { return header_; }

 private:
  std::string path_;
  std::ifstream in_;
  std::vector<std::string> header_;
  std::vector<std::string> wanted_;
  std::vector<int> index_;  // file column of each wanted column, -1 if absent
  long line_ = 1;
  bool have_prev_ = false;
  int64_t prev_t_ = 0;
  std::vector<std::string> fields_;
};

class CsvWriter {
 public:
  /// Creates (truncates) the file and writes the header `t_ns,<columns...>`. Throws
  /// std::runtime_error naming the file when it cannot be created.
  CsvWriter(std::string path, std::vector<std::string> columns);
  /// Writes what is buffered.
  ~CsvWriter();
  CsvWriter(CsvWriter&&) = default;
  CsvWriter& operator=(CsvWriter&&) = default;
  /// One row; values.size() must equal the number of columns (std::invalid_argument otherwise).
  /// Time must not go backwards (std::invalid_argument naming the file and both times). Rows are
  /// buffered (256 KiB): flush() puts them in the file.
  void write(int64_t t_ns, const std::vector<double>& values);
  void flush();
  long rows() const { return rows_; }

 private:
  std::string path_;
  std::ofstream out_;
  std::size_t columns_;
  long rows_ = 0;
  bool have_prev_ = false;
  int64_t prev_t_ = 0;
  std::string buffer_;
};

/// The shortest text that parses back to exactly v ("nan", "inf", "-inf" for non-finite).
std::string formatDouble(double v);

}  // namespace fusion::sensorlog
