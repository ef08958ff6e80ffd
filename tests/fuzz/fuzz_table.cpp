// libFuzzer harness: the table reader of every replay driver (core/sensorlog TableReader) and
// calendar times. The input is written to a file and read as the IMU log of a sensor-log folder
// (CSV with a header, ns stamps), as headerless CSVs (seconds with a clock drift and offset,
// milliseconds in the last column), and as RTKLIB's .pos (whitespace, % comments, a datetime in
// two fields). Every row must end in a sample or a
// LogFormatError; anything else is a finding.
#include <unistd.h>

#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <string>
#include <vector>

#include "fusion/sensorlog/table.hpp"

namespace {

using namespace fusion::sensorlog;

const std::string& path() {
  static const std::string p = "/tmp/fuzz_table_" + std::to_string(getpid()) + ".csv";
  return p;
}

void readAll(TableFormat format, TimeMap time, std::vector<FieldMap> fields) {
  try {
    TableReader r(path(), format, time, std::move(fields));
    int64_t t = 0;
    std::vector<double> v;
    for (int rows = 0; rows < 100000; ++rows) {
      try {
        if (!r.next(t, v)) break;
      } catch (const LogFormatError&) {
        // a malformed row: the reader goes on with the next one
      }
    }
  } catch (const LogFormatError&) {
    // refused at open (no header, unknown column)
  }
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  {
    FILE* f = std::fopen(path().c_str(), "wb");
    if (!f) return 0;
    std::fwrite(data, 1, size, f);
    std::fclose(f);
  }
  const std::string text(reinterpret_cast<const char*>(data), size);
  int64_t ns = 0;
  (void)parseCalendarTime(text.substr(0, 64), &ns);

  readAll({}, {"t_ns", "ns", 1.0, 0.0},
          {{"gyro_x_radps", "gyro_x_radps"},
           {"gyro_y_radps", "gyro_y_radps"},
           {"accel_z_mps2", "accel_z_mps2", 1.0, 0.0, true}});
  readAll({false, false, ""}, {"#0", "s", 1.000001, -3.0},
          {{"x", "#1", 1e-3, 0.0}, {"y", "#3", -1.0, 2.0, true}});
  readAll({false, false, "#"}, {"#6", "ms", 1.0, 0.0},
          {{"gx", "#0", 0.017, 0.0}, {"az", "#5", 9.81, 0.0}});
  readAll({true, false, "%"}, {"#0 #1", "datetime", 1.0, 0.5},
          {{"lat", "#2"}, {"lon", "#3"}, {"vn", "#14", 1.0, 0.0, true}});
  return 0;
}
