#include "fusion/sensorlog/csv.hpp"

#include "bounded_line.hpp"

#include <charconv>
#include <cmath>
#include <cstring>
#include <set>

namespace fusion::sensorlog {

namespace {

// A line longer than this is refused with its location, read without buffering it whole.
constexpr std::size_t kMaxLineChars = 65536;
std::string tooLong(std::size_t n) {
  return "a line of " + std::to_string(n) + " characters: longer than the " +
         std::to_string(kMaxLineChars) + " a sensor-log line may have (a corrupt file?)";
}

std::string describe(const std::string& file, long line, int column, const std::string& name,
                     const std::string& message) {
  std::string s = file;
  if (line > 0) s += ":" + std::to_string(line);
  s += ": ";
  if (column > 0) s += "column " + std::to_string(column) + " '" + name + "': ";
  return s + message;
}

void split(const std::string& line, std::vector<std::string>& out) {
  out.clear();
  std::size_t start = 0;
  for (;;) {
    const auto comma = line.find(',', start);
    std::string f =
        line.substr(start, comma == std::string::npos ? std::string::npos : comma - start);
    // tolerate surrounding spaces and a Windows line end
    const auto b = f.find_first_not_of(" \t\r");
    const auto e = f.find_last_not_of(" \t\r");
    out.push_back(b == std::string::npos ? std::string() : f.substr(b, e - b + 1));
    if (comma == std::string::npos) break;
    start = comma + 1;
  }
}

}  // namespace

LogFormatError::LogFormatError(const std::string& file, long line, int column,
                               const std::string& column_name, const std::string& message)
    : std::runtime_error(describe(file, line, column, column_name, message)),
      file_(file),
      line_(line),
      column_(column) {}

CsvReader::CsvReader(std::string path, std::vector<std::string> required,
                     std::vector<std::string> optional)
    : path_(std::move(path)), in_(path_) {
  if (!in_)
    throw LogFormatError(path_, 0, 0, "", std::string("cannot open: ") + std::strerror(errno));
  std::string line;
  std::size_t length = 0;
  if (!boundedGetline(in_, line, kMaxLineChars, &length))
    throw LogFormatError(path_, 1, 0, "", "empty file: no header line");
  if (length > kMaxLineChars) throw LogFormatError(path_, 1, 0, "", tooLong(length));
  split(line, header_);
  if (header_.empty() || header_[0] != "t_ns")
    throw LogFormatError(path_, 1, 1, header_.empty() ? "" : header_[0],
                         "the first column must be t_ns (sample time in integer nanoseconds)");
  std::set<std::string> seen;
  for (std::size_t i = 0; i < header_.size(); ++i)
    if (!seen.insert(header_[i]).second)
      throw LogFormatError(path_, 1, static_cast<int>(i + 1), header_[i],
                           "column name appears twice");
  auto find = [&](const std::string& c) {
    for (std::size_t i = 1; i < header_.size(); ++i)
      if (header_[i] == c) return static_cast<int>(i);
    return -1;
  };
  std::string missing;
  for (const auto& c : required) {
    if (find(c) < 0) missing += (missing.empty() ? "" : ", ") + c;
    wanted_.push_back(c);
    index_.push_back(find(c));
  }
  if (!missing.empty())
    throw LogFormatError(path_, 1, 0, "", "missing required column(s): " + missing);
  for (const auto& c : optional) {
    wanted_.push_back(c);
    index_.push_back(find(c));
  }
}

bool CsvReader::has(const std::string& column) const {
  for (std::size_t i = 0; i < wanted_.size(); ++i)
    if (wanted_[i] == column) return index_[i] >= 0;
  return false;
}

bool CsvReader::next(Row& row) {
  std::string line;
  for (;;) {
    std::size_t length = 0;
    if (!boundedGetline(in_, line, kMaxLineChars, &length)) return false;
    ++line_;
    if (length > kMaxLineChars) throw LogFormatError(path_, line_, 0, "", tooLong(length));
    if (line.find_first_not_of(" \t\r") != std::string::npos) break;
  }
  split(line, fields_);
  if (fields_.size() < header_.size())
    throw LogFormatError(path_, line_, 0, "",
                         "has " + std::to_string(fields_.size()) + " fields, the header " +
                             std::to_string(header_.size()));
  // t_ns: an integer
  int64_t t = 0;
  const std::string& ft = fields_[0];
  const auto r = std::from_chars(ft.data(), ft.data() + ft.size(), t);
  if (r.ec != std::errc() || r.ptr != ft.data() + ft.size() || ft.empty())
    throw LogFormatError(path_, line_, 1, "t_ns",
                         "not an integer number of nanoseconds: '" + ft + "'");
  if (have_prev_ && t < prev_t_)
    throw LogFormatError(
        path_, line_, 1, "t_ns",
        "time goes backwards (" + std::to_string(t) + " after " + std::to_string(prev_t_) + ")");
  prev_t_ = t;
  have_prev_ = true;
  row.t_ns = t;
  row.line = line_;
  row.values.resize(wanted_.size());
  for (std::size_t i = 0; i < wanted_.size(); ++i) {
    if (index_[i] < 0) {
      row.values[i] = std::numeric_limits<double>::quiet_NaN();
      continue;
    }
    const std::string& f = fields_[static_cast<std::size_t>(index_[i])];
    double v = 0;
    const auto res = std::from_chars(f.data(), f.data() + f.size(), v);
    if (f.empty() || res.ec != std::errc() || res.ptr != f.data() + f.size())
      throw LogFormatError(path_, line_, index_[i] + 1, wanted_[i], "not a number: '" + f + "'");
    row.values[i] = v;
  }
  return true;
}

namespace {

// Appends the shortest text that parses back to exactly v.
void appendDouble(std::string& out, double v) {
  if (std::isnan(v)) {
    out += "nan";
  } else if (std::isinf(v)) {
    out += v > 0 ? "inf" : "-inf";
  } else {
    char buf[64];
    const auto r = std::to_chars(buf, buf + sizeof buf, v);
    out.append(buf, r.ptr);
  }
}

// Rows gather in the writer's buffer and go to the file in blocks of about this size (one
// write(2) each, where the stream's own 8 KiB buffer took one per few rows).
constexpr std::size_t kBlock = 256 * 1024;

}  // namespace

std::string formatDouble(double v) {
  std::string s;
  appendDouble(s, v);
  return s;
}

CsvWriter::CsvWriter(std::string path, std::vector<std::string> columns)
    : path_(std::move(path)), out_(path_, std::ios::trunc), columns_(columns.size()) {
  if (!out_) throw std::runtime_error(path_ + ": cannot create: " + std::strerror(errno));
  buffer_.reserve(kBlock + 4096);
  buffer_ = "t_ns";
  for (const auto& c : columns)
    buffer_ += ',' + c;
  buffer_ += '\n';
}

CsvWriter::~CsvWriter() {
  flush();
}

void CsvWriter::flush() {
  out_.write(buffer_.data(), static_cast<std::streamsize>(buffer_.size()));
  buffer_.clear();
  out_.flush();
}

void CsvWriter::write(int64_t t_ns, const std::vector<double>& values) {
  if (values.size() != columns_)
    throw std::invalid_argument(path_ + ": row has " + std::to_string(values.size()) +
                                " values for " + std::to_string(columns_) + " columns");
  if (have_prev_ && t_ns < prev_t_)
    throw std::invalid_argument(path_ + ": time goes backwards (" + std::to_string(t_ns) +
                                " after " + std::to_string(prev_t_) + ")");
  prev_t_ = t_ns;
  have_prev_ = true;
  char buf[24];
  const auto r = std::to_chars(buf, buf + sizeof buf, t_ns);
  buffer_.append(buf, r.ptr);
  for (double v : values) {
    buffer_ += ',';
    appendDouble(buffer_, v);
  }
  buffer_ += '\n';
  ++rows_;
  if (buffer_.size() >= kBlock) {
    out_.write(buffer_.data(), static_cast<std::streamsize>(buffer_.size()));
    buffer_.clear();
  }
}

}  // namespace fusion::sensorlog
