#include "fusion/sensorlog/table.hpp"

#include "bounded_line.hpp"

#include <charconv>
#include <cmath>
#include <cstring>
#include <limits>
#include <sstream>

namespace fusion::sensorlog {

namespace {

// A line longer than this is refused whole (a corrupt file, not a sample): it would be split,
// parsed and echoed into the log.
constexpr std::size_t kMaxLineChars = 65536;

// A cell as a message shows it: its start and its length when it is long.
std::string clip(const std::string& cell) {
  constexpr std::size_t kShown = 60;
  if (cell.size() <= kShown) return cell;
  return cell.substr(0, kShown) + "... (" + std::to_string(cell.size()) + " characters)";
}

void splitLine(const std::string& line, bool whitespace, char delimiter,
               std::vector<std::string>& out) {
  out.clear();
  if (whitespace) {
    std::size_t i = 0;
    while (i < line.size()) {
      while (i < line.size() && (line[i] == ' ' || line[i] == '\t' || line[i] == '\r'))
        ++i;
      if (i >= line.size()) break;
      std::size_t j = i;
      while (j < line.size() && line[j] != ' ' && line[j] != '\t' && line[j] != '\r')
        ++j;
      out.push_back(line.substr(i, j - i));
      i = j;
    }
    return;
  }
  std::size_t start = 0;
  for (;;) {
    const auto comma = line.find(delimiter, start);
    std::string f =
        line.substr(start, comma == std::string::npos ? std::string::npos : comma - start);
    const auto b = f.find_first_not_of(" \t\r\"");
    const auto e = f.find_last_not_of(" \t\r\"");
    out.push_back(b == std::string::npos ? std::string() : f.substr(b, e - b + 1));
    if (comma == std::string::npos) break;
    start = comma + 1;
  }
}

bool parseNumber(const std::string& s, double* v) {
  if (s.empty()) return false;
  const char* b = s.data();
  if (*b == '+') ++b;
  const auto r = std::from_chars(b, s.data() + s.size(), *v);
  return r.ec == std::errc() && r.ptr == s.data() + s.size();
}

int64_t daysFromCivil(int64_t y, unsigned m, unsigned d) {  // Howard Hinnant's algorithm
  y -= m <= 2;
  const int64_t era = (y >= 0 ? y : y - 399) / 400;
  const unsigned yoe = static_cast<unsigned>(y - era * 400);
  const unsigned doy = (153 * (m + (m > 2 ? -3 : 9)) + 2) / 5 + d - 1;
  const unsigned doe = yoe * 365 + yoe / 4 - yoe / 100 + doy;
  return era * 146097 + static_cast<int64_t>(doe) - 719468;
}

}  // namespace

bool parseCalendarTime(const std::string& text, int64_t* ns) {
  int y = 0, mo = 0, d = 0, h = 0, mi = 0;
  char s1 = 0, s2 = 0;
  double sec = 0;
  std::istringstream is(text);
  is >> y >> s1 >> mo >> s2 >> d;
  if (!is || (s1 != '/' && s1 != '-') || s2 != s1) return false;
  char c1 = 0, c2 = 0;
  is >> h >> c1 >> mi >> c2 >> sec;
  if (!is || c1 != ':' || c2 != ':') return false;
  is >> std::ws;
  if (!is.eof()) return false;
  if (mo < 1 || mo > 12 || d < 1 || d > 31 || h < 0 || h > 23 || mi < 0 || mi > 59 || sec < 0 ||
      sec >= 61)
    return false;
  // int64 nanoseconds since 1970 reach from 1677 to 2262: beyond, the arithmetic would overflow.
  if (y < 1678 || y > 2261) return false;
  const int64_t days = daysFromCivil(y, static_cast<unsigned>(mo), static_cast<unsigned>(d));
  *ns = (days * 86400 + h * 3600 + mi * 60) * 1'000'000'000LL + std::llround(sec * 1e9);
  return true;
}

TableReader::TableReader(std::string path, TableFormat format, TimeMap time,
                         std::vector<FieldMap> fields)
    : path_(std::move(path)),
      format_(std::move(format)),
      time_(std::move(time)),
      fields_(std::move(fields)),
      in_(path_) {
  if (!in_)
    throw LogFormatError(path_, 0, 0, "", std::string("cannot open: ") + std::strerror(errno));
  static const char* kUnits[] = {"ns", "us", "ms", "s", "datetime"};
  bool unit_ok = false;
  for (const char* u : kUnits)
    unit_ok = unit_ok || time_.unit == u;
  if (!unit_ok)
    throw LogFormatError(path_, 0, 0, "",
                         "time unit '" + time_.unit + "' is not one of ns, us, ms, s, datetime");
  if (format_.header) {
    if (!readLine()) throw LogFormatError(path_, line_, 0, "", "empty file: no header line");
    header_ = cells_;
  }
  time_cols_ = resolve(time_.column, "time");
  if (time_cols_.size() > 1 && time_.unit != "datetime")
    throw LogFormatError(
        path_, line_, 0, "",
        "time column '" + time_.column + "' joins several fields: unit must be datetime");
  for (const auto& f : fields_) {
    try {
      const auto cols = resolve(f.column, f.name);
      if (cols.size() != 1)
        throw LogFormatError(path_, line_, 0, "",
                             f.name + ": one column expected, got '" + f.column + "'");
      field_col_.push_back(cols[0]);
    } catch (const LogFormatError&) {
      if (!f.optional) throw;
      field_col_.push_back(-1);
    }
  }
}

bool TableReader::has(const std::string& field) const {
  for (std::size_t i = 0; i < fields_.size(); ++i)
    if (fields_[i].name == field) return field_col_[i] >= 0;
  return false;
}

std::vector<int> TableReader::resolve(const std::string& ref, const std::string& what) const {
  std::vector<int> out;
  if (!ref.empty() && ref[0] == '#') {
    std::istringstream is(ref);
    std::string tok;
    while (is >> tok) {
      int idx = -1;
      const auto r = std::from_chars(tok.data() + 1, tok.data() + tok.size(), idx);
      if (tok.size() < 2 || tok[0] != '#' || r.ec != std::errc() ||
          r.ptr != tok.data() + tok.size() || idx < 0)
        throw LogFormatError(path_, 0, 0, "",
                             what + ": bad column index '" + ref + "' (use #0, #1 ...)");
      out.push_back(idx);
    }
    return out;
  }
  for (std::size_t i = 0; i < header_.size(); ++i)
    if (header_[i] == ref) return {static_cast<int>(i)};
  std::string known;
  for (const auto& h : header_)
    known += (known.empty() ? "'" : ", '") + h + "'";
  throw LogFormatError(path_, format_.header ? line_ : 0, 0, "",
                       "missing column '" + ref + "' for " + what +
                           (format_.header ? " (the file has: " + known + ")"
                                           : " (the file has no header: use #N indices)"));
}

bool TableReader::readLine() {
  std::string line;
  std::size_t length = 0;
  while (boundedGetline(in_, line, kMaxLineChars, &length)) {
    ++line_;
    if (length > kMaxLineChars)
      throw LogFormatError(path_, line_, 0, "",
                           "a line of " + std::to_string(length) + " characters: longer than the " +
                               std::to_string(kMaxLineChars) +
                               " a sensor-log line may have (a corrupt file?)");
    if (line.find_first_not_of(" \t\r") == std::string::npos) continue;
    if (!format_.comment.empty() && line.compare(0, format_.comment.size(), format_.comment) == 0)
      continue;
    splitLine(line, format_.whitespace, format_.delimiter, cells_);
    return true;
  }
  return false;
}

// A cell that holds another separator: the file is split on a delimiter it does not use.
std::string TableReader::delimiterHint(const std::string& cell) const {
  if (format_.whitespace) return "";
  for (const char d : {';', '\t', '|', ',', ' '})
    if (d != format_.delimiter && cell.find(d) != std::string::npos)
      return std::string(" (the fields are split on '") +
             (format_.delimiter == '\t' ? "\\t" : std::string(1, format_.delimiter)) +
             "', but this one holds '" + (d == '\t' ? "\\t" : std::string(1, d)) +
             "': set the driver's `delimiter`" + (d == ' ' ? " or `format: whitespace`" : "") + ")";
  return "";
}

bool TableReader::next(int64_t& t_ns, std::vector<double>& values) {
  if (!readLine()) return false;
  auto cell = [&](int col, const std::string& name) -> const std::string& {
    if (col >= static_cast<int>(cells_.size()))
      throw LogFormatError(
          path_, line_, col + 1, name,
          "missing: the line has only " + std::to_string(cells_.size()) + " fields");
    return cells_[static_cast<std::size_t>(col)];
  };
  // time
  const std::string& first = cell(time_cols_[0], time_.column);
  if (time_.unit == "ns" && time_.scale == 1.0) {
    int64_t t = 0;
    const auto r = std::from_chars(first.data(), first.data() + first.size(), t);
    if (first.empty() || r.ec != std::errc() || r.ptr != first.data() + first.size())
      throw LogFormatError(path_, line_, time_cols_[0] + 1, time_.column,
                           "not an integer number of nanoseconds: '" + clip(first) + "'");
    t_ns = t + std::llround(time_.offset_s * 1e9);
  } else if (time_.unit == "datetime") {
    std::string text;
    for (int c : time_cols_)
      text += (text.empty() ? "" : " ") + cell(c, time_.column);
    int64_t t = 0;
    if (!parseCalendarTime(text, &t))
      throw LogFormatError(path_, line_, time_cols_[0] + 1, time_.column,
                           "not a date and time (YYYY/MM/DD hh:mm:ss.sss): '" + clip(text) + "'");
    // Exact integer nanoseconds unless a clock scale is asked for.
    t_ns = time_.scale == 1.0
               ? t + std::llround(time_.offset_s * 1e9)
               : std::llround(static_cast<double>(t) * time_.scale + time_.offset_s * 1e9);
  } else {
    double v = 0;
    if (!parseNumber(first, &v) || !std::isfinite(v))
      throw LogFormatError(path_, line_, time_cols_[0] + 1, time_.column,
                           "not a number: '" + clip(first) + "'" + delimiterHint(first));
    const double to_s = time_.unit == "s"    ? 1.0
                        : time_.unit == "ms" ? 1e-3
                        : time_.unit == "us" ? 1e-6
                                             : 1e-9;
    t_ns = std::llround((v * to_s * time_.scale + time_.offset_s) * 1e9);
  }
  values.resize(fields_.size());
  for (std::size_t i = 0; i < fields_.size(); ++i) {
    if (field_col_[i] < 0) {
      values[i] = std::numeric_limits<double>::quiet_NaN();
      continue;
    }
    const std::string& s = cell(field_col_[i], fields_[i].column);
    double v = 0;
    if (!parseNumber(s, &v))
      throw LogFormatError(path_, line_, field_col_[i] + 1, fields_[i].column,
                           "not a number: '" + clip(s) + "'" + delimiterHint(s));
    values[i] = v * fields_[i].scale + fields_[i].offset;
  }
  return true;
}

}  // namespace fusion::sensorlog
