#include "fusion/runlog/faults.hpp"

#include <algorithm>
#include <charconv>
#include <fstream>
#include <stdexcept>

#include "fusion/sensorlog/csv.hpp"

namespace fusion::runlog {
namespace {

constexpr const char* kHeader = "t_ns,end_ns,sensor,kind,detail";

void checkText(const std::string& path, const std::string& what, const std::string& v,
               bool comma_ok) {
  if (v.find_first_of(comma_ok ? "\r\n" : ",\r\n") != std::string::npos)
    throw std::invalid_argument(path + ": fault " + what + " '" + v + "' contains a " +
                                (comma_ok ? "line break" : "comma or a line break"));
}

}  // namespace

void writeFaults(const std::string& path, std::vector<FaultRecord> faults) {
  std::stable_sort(faults.begin(), faults.end(),
                   [](const FaultRecord& a, const FaultRecord& b) { return a.t_ns < b.t_ns; });
  for (const auto& f : faults) {
    checkText(path, "sensor", f.sensor, false);
    checkText(path, "kind", f.kind, false);
    checkText(path, "detail", f.detail, true);
    if (f.end_ns < f.t_ns)
      throw std::invalid_argument(path + ": fault " + f.sensor + " " + f.kind + " ends (" +
                                  std::to_string(f.end_ns) + " ns) before it starts (" +
                                  std::to_string(f.t_ns) + " ns)");
  }
  std::ofstream out(path, std::ios::trunc);
  if (!out) throw std::runtime_error("cannot create " + path);
  out << kHeader << '\n';
  for (const auto& f : faults)
    out << f.t_ns << ',' << f.end_ns << ',' << f.sensor << ',' << f.kind << ',' << f.detail << '\n';
  if (!out.flush()) throw std::runtime_error("cannot write " + path);
}

std::vector<FaultRecord> readFaults(const std::string& path) {
  using sensorlog::LogFormatError;
  std::ifstream in(path);
  if (!in) throw LogFormatError(path, 0, 0, "", "cannot open");
  std::string line;
  if (!std::getline(in, line)) throw LogFormatError(path, 1, 0, "", "empty file");
  if (!line.empty() && line.back() == '\r') line.pop_back();
  if (line != kHeader)
    throw LogFormatError(path, 1, 0, "",
                         std::string("header must be '") + kHeader + "', got '" + line + "'");
  static const char* kNames[] = {"t_ns", "end_ns", "sensor", "kind", "detail"};
  std::vector<FaultRecord> out;
  long n = 1;
  while (std::getline(in, line)) {
    ++n;
    if (!line.empty() && line.back() == '\r') line.pop_back();
    if (line.empty()) continue;
    std::string field[5];
    std::size_t pos = 0;
    for (int i = 0; i < 4; ++i) {
      const std::size_t comma = line.find(',', pos);
      if (comma == std::string::npos)
        throw LogFormatError(path, n, i + 1, kNames[i],
                             "expected 5 fields (the last, detail, may be empty)");
      field[i] = line.substr(pos, comma - pos);
      pos = comma + 1;
    }
    field[4] = line.substr(pos);
    FaultRecord f;
    int64_t* ints[] = {&f.t_ns, &f.end_ns};
    for (int i = 0; i < 2; ++i) {
      const std::string& s = field[i];
      const auto r = std::from_chars(s.data(), s.data() + s.size(), *ints[i]);
      if (s.empty() || r.ec != std::errc() || r.ptr != s.data() + s.size())
        throw LogFormatError(path, n, i + 1, kNames[i], "not an integer: '" + s + "'");
    }
    if (f.end_ns < f.t_ns) throw LogFormatError(path, n, 2, "end_ns", "ends before it starts");
    if (!out.empty() && f.t_ns < out.back().t_ns)
      throw LogFormatError(path, n, 1, "t_ns", "time goes backwards");
    f.sensor = field[2];
    f.kind = field[3];
    f.detail = field[4];
    out.push_back(std::move(f));
  }
  return out;
}

}  // namespace fusion::runlog
