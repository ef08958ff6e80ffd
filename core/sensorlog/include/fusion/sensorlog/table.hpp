#pragma once
// Reading any delimited text table as a stream of samples: the replay drivers' way into a sensor
// log folder *and* into foreign files (a vendor CSV with a header, a headerless CSV, RTKLIB's
// whitespace-separated .pos), through a column mapping with unit conversions, so a dataset
// replays without a conversion script.
//
// A column is referenced by its header name ("Gyroscope X (deg/s)") or by its 0-based index
// ("#3"); a time made of several fields (date and time of day) joins them: "#0 #1".
// Every value becomes value * scale + offset. Time units: ns (integer, exact), us, ms, s, or
// datetime ("YYYY/MM/DD hh:mm:ss.sss" or with '-', read as a calendar time without leap seconds:
// the time scale is the column's own, GPST for RTKLIB) -> ns since 1970-01-01, then
// t_ns = round(t * time_scale + time_offset_s * 1e9).
// Errors name file, line and column (LogFormatError): a missing column at open, a bad number or
// a short line at next(). Non-decreasing time is the caller's rule (replay counts and drops).

#include <cstdint>
#include <fstream>
#include <string>
#include <vector>

#include "fusion/sensorlog/csv.hpp"
#include "fusion/sensorlog/row_source.hpp"

namespace fusion::sensorlog {

struct TableFormat {
  bool whitespace = false;   // fields separated by runs of spaces/tabs instead of `delimiter`
  bool header = true;        // the first non-comment line names the columns
  std::string comment = "";  // lines starting with this are skipped ("%" for RTKLIB, "#")
  char delimiter = ',';      // the field separator when not whitespace (',', ';', '\t', '|')
};

struct FieldMap {
  std::string name;    // what the value is (gyro_x_radps ...), used in messages
  std::string column;  // header name, "#N", or several "#N" joined by spaces (datetime only)
  double scale = 1.0, offset = 0.0;
  bool optional = false;  // absent column -> NaN instead of an error
};

struct TimeMap {
  std::string column = "t_ns";
  std::string unit = "ns";  // ns | us | ms | s | datetime
  double scale = 1.0;       // applied to seconds before the offset (clock drift)
  double offset_s = 0.0;
};

/// ns since 1970 of a calendar date and time ("2025/07/08 19:34:18.499"); false if malformed.
bool parseCalendarTime(const std::string& text, int64_t* ns);

class TableReader : public RowSource {
 public:
  /// Opens the file and resolves every column; throws LogFormatError (cannot open, no header,
  /// unknown column with the file's column names listed, bad time unit).
  TableReader(std::string path, TableFormat format, TimeMap time, std::vector<FieldMap> fields);
  /// The next sample; false at the end. Throws LogFormatError for a malformed line; the reader
  /// stays usable (the next call reads the following line).
  bool next(int64_t& t_ns, std::vector<double>& values) override;
  /// "path:line" of the last line read.
  std::string where() const override { return path_ + ":" + std::to_string(line_); }
  long line() const { return line_; }
  const std::string& path() const { return path_; }
  bool has(const std::string& field) const;

 private:
  std::vector<int> resolve(const std::string& ref, const std::string& what) const;
  bool readLine();
  std::string delimiterHint(const std::string& cell) const;
  std::string path_;
  TableFormat format_;
  TimeMap time_;
  std::vector<FieldMap> fields_;
  std::ifstream in_;
  std::vector<std::string> header_, cells_;
  std::vector<int> time_cols_;
  std::vector<int> field_col_;  // -1 for an absent optional field
  long line_ = 0;
};

}  // namespace fusion::sensorlog
