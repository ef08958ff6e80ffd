#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <cstring>
#include <fstream>
#include <random>

#include "fusion/sensorlog/csv.hpp"
#include "fusion/sensorlog/table.hpp"

using namespace fusion::sensorlog;

namespace {

std::string tempFile(const std::string& name, const std::string& content) {
  const std::string path = "/tmp/fusion-sensorlog-" + std::to_string(getpid()) + "-" + name;
  std::ofstream(path) << content;
  return path;
}

std::string errorOf(const std::string& path, std::vector<std::string> req,
                    std::vector<std::string> opt = {}) {
  try {
    CsvReader r(path, std::move(req), std::move(opt));
    Row row;
    while (r.next(row)) {
    }
  } catch (const LogFormatError& e) {
    return e.what();
  }
  return "";
}

const std::vector<std::string> kImu = {"gyro_x_radps", "gyro_y_radps", "gyro_z_radps",
                                       "accel_x_mps2", "accel_y_mps2", "accel_z_mps2"};

}  // namespace

TEST(SensorLog, ReadsRequiredOptionalAndIgnoresExtraColumns) {
  const auto p = tempFile("imu.csv",
                          "t_ns,gyro_x_radps,gyro_y_radps,gyro_z_radps,accel_x_mps2,accel_y_mps2,"
                          "accel_z_mps2,vendor_flags\n"
                          "0,0.1,0.2,0.3,0,0,-9.81,7\n"
                          "\n"
                          "10000000, 0.1 ,0.2,0.3,0,0,-9.81,7\r\n"
                          "10000000,1e-3,-2.5E+1,0,0,0,-9.81,7\n");
  CsvReader r(p, kImu, {"temperature_c"});
  EXPECT_FALSE(r.has("temperature_c"));
  Row row;
  ASSERT_TRUE(r.next(row));
  EXPECT_EQ(row.t_ns, 0);
  EXPECT_EQ(row.values.size(), 7u);
  EXPECT_DOUBLE_EQ(row.values[5], -9.81);
  EXPECT_TRUE(std::isnan(row.values[6]));  // missing optional column
  ASSERT_TRUE(r.next(row));                // empty line skipped, spaces and \r tolerated
  EXPECT_EQ(row.line, 4);
  EXPECT_DOUBLE_EQ(row.values[0], 0.1);
  ASSERT_TRUE(r.next(row));  // equal times are allowed (non-decreasing)
  EXPECT_DOUBLE_EQ(row.values[1], -25.0);
  EXPECT_FALSE(r.next(row));
}

TEST(SensorLog, MalformedFilesNameFileLineAndColumn) {
  const std::string h =
      "t_ns,gyro_x_radps,gyro_y_radps,gyro_z_radps,accel_x_mps2,accel_y_mps2,accel_z_mps2\n";
  auto p = tempFile("bad_number.csv", h + "0,0,0,0,0,0,-9.8\n10,0,abc,0,0,0,-9.8\n");
  EXPECT_EQ(errorOf(p, kImu), p + ":3: column 3 'gyro_y_radps': not a number: 'abc'");
  p = tempFile("backwards.csv", h + "100,0,0,0,0,0,-9.8\n50,0,0,0,0,0,-9.8\n");
  EXPECT_EQ(errorOf(p, kImu), p + ":3: column 1 't_ns': time goes backwards (50 after 100)");
  p = tempFile("bad_time.csv", h + "1.5,0,0,0,0,0,-9.8\n");
  EXPECT_EQ(errorOf(p, kImu),
            p + ":2: column 1 't_ns': not an integer number of nanoseconds: '1.5'");
  p = tempFile("missing.csv", "t_ns,gyro_x_radps,accel_z_mps2\n");
  EXPECT_EQ(errorOf(p, kImu),
            p + ":1: missing required column(s): gyro_y_radps, gyro_z_radps, accel_x_mps2, "
                "accel_y_mps2");
  p = tempFile("short.csv", h + "0,0,0\n");
  EXPECT_EQ(errorOf(p, kImu), p + ":2: has 3 fields, the header 7");
  p = tempFile("no_time.csv", "time,gyro_x_radps\n");
  EXPECT_EQ(errorOf(p, {"gyro_x_radps"}),
            p + ":1: column 1 'time': the first column must be t_ns (sample time in integer "
                "nanoseconds)");
  p = tempFile("dup.csv", "t_ns,a,a\n");
  EXPECT_EQ(errorOf(p, {"a"}), p + ":1: column 3 'a': column name appears twice");
  p = tempFile("empty.csv", "");
  EXPECT_EQ(errorOf(p, {"a"}), p + ":1: empty file: no header line");
  EXPECT_EQ(errorOf("/nonexistent/imu.csv", {"a"}),
            "/nonexistent/imu.csv: cannot open: No such file or directory");
  p = tempFile("empty_field.csv", "t_ns,a\n0,\n");
  EXPECT_EQ(errorOf(p, {"a"}), p + ":2: column 2 'a': not a number: ''");
}

TEST(SensorLog, WriterRoundTripsBitIdenticalAndIsByteStable) {
  std::mt19937_64 rng(3);
  std::normal_distribution<double> g(0, 1e3);
  std::vector<std::vector<double>> rows;
  for (int i = 0; i < 1000; ++i)
    rows.push_back({g(rng), g(rng) * 1e-12, std::ldexp(g(rng), 600)});
  rows.push_back({std::numeric_limits<double>::quiet_NaN(), -0.0, 5e-324});
  const std::string p1 = "/tmp/fusion-sensorlog-rt1-" + std::to_string(getpid()) + ".csv";
  const std::string p2 = "/tmp/fusion-sensorlog-rt2-" + std::to_string(getpid()) + ".csv";
  for (const auto& p : {p1, p2}) {
    CsvWriter w(p, {"a", "b", "c"});
    for (std::size_t i = 0; i < rows.size(); ++i)
      w.write(static_cast<int64_t>(i) * 1000, rows[i]);
    EXPECT_EQ(w.rows(), 1001);
  }
  std::ifstream f1(p1), f2(p2);
  const std::string s1((std::istreambuf_iterator<char>(f1)), {}),
      s2((std::istreambuf_iterator<char>(f2)), {});
  EXPECT_EQ(s1, s2);
  CsvReader r(p1, {"a", "b", "c"});
  Row row;
  for (std::size_t i = 0; i < rows.size(); ++i) {
    ASSERT_TRUE(r.next(row));
    EXPECT_EQ(row.t_ns, static_cast<int64_t>(i) * 1000);
    for (int k = 0; k < 3; ++k) {
      if (std::isnan(rows[i][k])) {
        EXPECT_TRUE(std::isnan(row.values[k]));
      } else {
        EXPECT_EQ(std::memcmp(&row.values[k], &rows[i][k], sizeof(double)), 0) << i << " " << k;
      }
    }
  }
  CsvWriter w(p1, {"a"});
  EXPECT_THROW(w.write(0, {1, 2}), std::invalid_argument);
  w.write(10, {1});
  EXPECT_THROW(w.write(5, {1}), std::invalid_argument);
  EXPECT_THROW(CsvWriter("/nonexistent/dir/x.csv", {"a"}), std::runtime_error);
  EXPECT_EQ(formatDouble(0.1), "0.1");
  EXPECT_EQ(formatDouble(-9.80665), "-9.80665");
}

// A 10 MB line between good ones: refused whole with its length (not echoed into the message),
// and the reader goes on with the next line.
TEST(SensorLog, AHugeLineIsRefusedByItsLengthAndTheReaderGoesOn) {
  const std::string huge(10'000'000, '7');
  const std::string path = tempFile("huge.csv", "t_ns,x\n1,1.5\n" + huge + ",2\n3,3.5\n");
  TableReader r(path, TableFormat{}, TimeMap{}, {FieldMap{"x", "x", 1.0, 0.0, false}});
  int64_t t = 0;
  std::vector<double> v;
  ASSERT_TRUE(r.next(t, v));
  EXPECT_EQ(t, 1);
  try {
    r.next(t, v);
    FAIL() << "a 10 MB line was read";
  } catch (const LogFormatError& e) {
    const std::string w = e.what();
    EXPECT_NE(w.find(":3"), std::string::npos) << w.substr(0, 200);
    EXPECT_NE(w.find("a line of 10000002 characters"), std::string::npos) << w.substr(0, 200);
    EXPECT_LT(w.size(), 400u);
  }
  ASSERT_TRUE(r.next(t, v));
  EXPECT_EQ(t, 3);
  EXPECT_DOUBLE_EQ(v[0], 3.5);
  std::remove(path.c_str());
}

TEST(SensorLog, CalendarTimesOutsideTheNanosecondRangeAreRefusedNotOverflowed) {
  int64_t ns = 0;
  ASSERT_TRUE(parseCalendarTime("2025/07/08 19:34:18.499", &ns));
  EXPECT_EQ(ns, 1752003258499000000LL);
  EXPECT_FALSE(parseCalendarTime("99999999/01/01 00:00:00", &ns));
  EXPECT_FALSE(parseCalendarTime("1600/01/01 00:00:00", &ns));
  EXPECT_TRUE(parseCalendarTime("2261/12/31 23:59:59", &ns));
}

// A ';'-separated file (many European spreadsheets): read with `delimiter`, and without it the
// message says which separator the cell holds instead of only "not a number".
TEST(SensorLog, ADelimiterOtherThanACommaIsReadAndNamedWhenMissing) {
  const std::string path = tempFile("semi.csv", "t_ns;x\n1;1.5\n2;2.5\n");
  TableFormat semi;
  semi.delimiter = ';';
  TableReader r(path, semi, TimeMap{}, {FieldMap{"x", "x", 1.0, 0.0, false}});
  int64_t t = 0;
  std::vector<double> v;
  ASSERT_TRUE(r.next(t, v));
  EXPECT_EQ(t, 1);
  EXPECT_DOUBLE_EQ(v[0], 1.5);
  TableFormat plain;
  plain.header = false;
  TimeMap tm;
  tm.column = "#0";
  tm.unit = "s";
  TableReader wrong(path, plain, tm, {FieldMap{"x", "#1", 1.0, 0.0, false}});
  try {
    wrong.next(t, v);
    FAIL() << "a ';' file read as ','";
  } catch (const LogFormatError& e) {
    EXPECT_NE(std::string(e.what()).find("not a number: 't_ns;x' (the fields are split on ',', "
                                         "but this one holds ';': set the driver's `delimiter`)"),
              std::string::npos)
        << e.what();
  }
  std::remove(path.c_str());
}

// A line far longer than the bound is refused without being held: a 300 MB line costs the
// bound (reading it whole took 2.1 GB).
TEST(SensorLog, AHugeLineIsNotHeldWhole) {
  const std::string path = tempFile("big.csv", "");
  {
    std::FILE* f = std::fopen(path.c_str(), "w");
    std::fputs("t_ns,x\n1,", f);
    std::string chunk(1 << 20, '9');
    for (int i = 0; i < 300; ++i)
      std::fwrite(chunk.data(), 1, chunk.size(), f);
    std::fputs("\n2,2.5\n", f);
    std::fclose(f);
  }
  TableReader r(path, TableFormat{}, TimeMap{}, {FieldMap{"x", "x", 1.0, 0.0, false}});
  int64_t t = 0;
  std::vector<double> v;
  const auto rss = [] {
    std::FILE* f = std::fopen("/proc/self/status", "r");
    char line[256];
    long kb = 0;
    while (f && std::fgets(line, sizeof line, f))
      if (std::sscanf(line, "VmHWM: %ld kB", &kb) == 1) break;
    if (f) std::fclose(f);
    return kb;
  };
  const long before = rss();
  EXPECT_THROW(r.next(t, v), LogFormatError);
  EXPECT_LT(rss() - before, 100 * 1024) << "kB of peak memory for one refused line";
  ASSERT_TRUE(r.next(t, v));
  EXPECT_EQ(t, 2);
  std::remove(path.c_str());
}
