#pragma once
// What the RINEX readers (rinex_obs.cpp, rinex_nav.cpp) share, and nothing else includes: the
// file as lines with located errors, the whole-file read with its size bound, dates, and the
// first header line.
#include <algorithm>
#include <cctype>
#include <cstdlib>
#include <fstream>
#include <optional>
#include <sstream>
#include <string>
#include <vector>

#include "fusion/gnss/rinex.hpp"

namespace fusion::gnss::rinex_detail {

inline constexpr std::size_t kMaxFileBytes = std::size_t{1}
                                             << 30;  // 1 GiB: a day at 1 Hz is far less

/// The text of a file split into lines (CR stripped), with the name for messages.
class Lines {
 public:
  Lines(const std::string& text, std::string name) : name_(std::move(name)) {
    std::size_t start = 0;
    while (start < text.size()) {
      std::size_t end = text.find('\n', start);
      if (end == std::string::npos) end = text.size();
      std::string line = text.substr(start, end - start);
      if (!line.empty() && line.back() == '\r') line.pop_back();
      lines_.push_back(std::move(line));
      start = end + 1;
    }
  }
  std::size_t size() const { return lines_.size(); }
  const std::string& operator[](std::size_t i) const { return lines_[i]; }
  const std::string& name() const { return name_; }

  [[noreturn]] void fail(std::size_t index, std::size_t col, const std::string& what) const {
    throw RinexError(name_ + ":" + std::to_string(index + 1) + ":" + std::to_string(col + 1) +
                     ": " + what);
  }

  /// Columns [col, col + width) of a line, blank-padded when the line is shorter.
  std::string field(std::size_t index, std::size_t col, std::size_t width) const {
    const std::string& l = lines_[index];
    std::string f = col < l.size() ? l.substr(col, width) : std::string();
    f.resize(width, ' ');
    return f;
  }

  static std::string trim(const std::string& s) {
    const auto b = s.find_first_not_of(' ');
    if (b == std::string::npos) return {};
    const auto e = s.find_last_not_of(' ');
    return s.substr(b, e - b + 1);
  }

  /// A floating-point field ('D' exponents allowed); blank gives `blank`.
  double number(std::size_t index, std::size_t col, std::size_t width, const char* what,
                double blank = kNaN) const {
    std::string t = trim(field(index, col, width));
    if (t.empty()) return blank;
    for (char& c : t)
      if (c == 'D' || c == 'd') c = 'E';
    char* end = nullptr;
    const double v = std::strtod(t.c_str(), &end);
    if (end != t.c_str() + t.size() || !std::isfinite(v)) {
      const std::string raw = field(index, col, width);
      fail(index, col + raw.find_first_not_of(' '),
           std::string("expected ") + what + " (a number in columns " + std::to_string(col + 1) +
               "-" + std::to_string(col + width) + "), found \"" + trim(raw) + "\"");
    }
    return v;
  }

  /// An integer field; blank is an error unless a default is given.
  long integer(std::size_t index, std::size_t col, std::size_t width, const char* what,
               std::optional<long> blank = std::nullopt) const {
    const std::string raw = field(index, col, width);
    const std::string t = trim(raw);
    if (t.empty()) {
      if (blank) return *blank;
      fail(index, col,
           std::string("expected ") + what + " in columns " + std::to_string(col + 1) + "-" +
               std::to_string(col + width) + ", found blanks");
    }
    char* end = nullptr;
    const long v = std::strtol(t.c_str(), &end, 10);
    if (end != t.c_str() + t.size())
      fail(index, col + raw.find_first_not_of(' '),
           std::string("expected ") + what + " (an integer in columns " + std::to_string(col + 1) +
               "-" + std::to_string(col + width) + "), found \"" + t + "\"");
    return v;
  }

  std::string label(std::size_t index) const { return trim(field(index, 60, 20)); }

 private:
  std::string name_;
  std::vector<std::string> lines_;
};

inline std::string readWholeFile(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw RinexError(path + ": cannot open the file");
  in.seekg(0, std::ios::end);
  const auto size = in.tellg();
  if (size < 0) throw RinexError(path + ": cannot read the file (is it a directory?)");
  if (static_cast<std::size_t>(size) > kMaxFileBytes)
    throw RinexError(path + ": " + std::to_string(static_cast<long long>(size)) +
                     " bytes is larger than the 1 GiB a RINEX file may have here");
  in.seekg(0);
  std::string text(static_cast<std::size_t>(size), '\0');
  in.read(text.data(), size);
  if (!in) throw RinexError(path + ": cannot read the file");
  return text;
}

inline int fullYear(long yy) {
  return static_cast<int>(yy < 80 ? 2000 + yy : (yy < 100 ? 1900 + yy : yy));
}

inline GpsTime epochTime(const Lines& L, std::size_t i, long year, long month, long day, long hour,
                         long minute, double second, std::size_t col) {
  if (year < 0 || (year >= 100 && (year < 1980 || year > 2200)) || month < 1 || month > 12 ||
      day < 1 || day > 31 || hour < 0 || hour > 23 || minute < 0 || minute > 59 ||
      !(second >= 0 && second < 61))
    L.fail(i, col,
           "not a valid date and time: " + std::to_string(year) + "-" + std::to_string(month) +
               "-" + std::to_string(day) + " " + std::to_string(hour) + ":" +
               std::to_string(minute) + ":" + std::to_string(second));
  return GpsTime::fromCalendar(fullYear(year), static_cast<int>(month), static_cast<int>(day),
                               static_cast<int>(hour), static_cast<int>(minute), second);
}

/// Common first header line: version, file type letter, system letter.
struct FirstLine {
  double version;
  char type;
  char system;
};

inline FirstLine firstLine(const Lines& L, const char* expected_label) {
  if (L.size() == 0) throw RinexError(L.name() + ":1:1: the file is empty");
  if (L.label(0) != "RINEX VERSION / TYPE")
    L.fail(0, 60,
           std::string("expected the header label \"RINEX VERSION / TYPE\" (this is not a "
                       "RINEX ") +
               expected_label + " file)");
  FirstLine f{};
  f.version = L.number(0, 0, 9, "the RINEX version");
  if (!(f.version >= 2.0 && f.version < 4.0))
    L.fail(
        0, 0,
        "RINEX version " + Lines::trim(L.field(0, 0, 9)) + " is not supported (2.xx and 3.0x are)");
  f.type = L.field(0, 20, 1)[0];
  f.system = L.field(0, 40, 1)[0];
  if (f.system == ' ') f.system = 'G';
  return f;
}

}  // namespace fusion::gnss::rinex_detail
