#include "fusion/runlog/health.hpp"

#include <cmath>

namespace fusion::runlog {

const std::vector<std::string>& healthColumns() {
  static const std::vector<std::string> c = {"status",   "nis",      "nis_dof",  "last_accepted",
                                             "accepted", "rejected", "isolated", "cpu_s"};
  return c;
}

std::vector<double> healthValues(const HealthRecord& r) {
  return {double(r.status),   r.nis,
          double(r.nis_dof),  r.last_accepted ? 1.0 : 0.0,
          double(r.accepted), double(r.rejected),
          double(r.isolated), r.cpu_s};
}

HealthWriter::HealthWriter(const std::string& path) : csv_(path, healthColumns()) {}

void HealthWriter::write(const HealthRecord& r) {
  csv_.write(r.t_ns, healthValues(r));
}

namespace {
std::vector<std::string> requiredHealthColumns() {
  const auto& c = healthColumns();
  return {c.begin(), c.end() - 1};  // all but cpu_s
}
}  // namespace

HealthReader::HealthReader(const std::string& path)
    : csv_(path, requiredHealthColumns(), {"cpu_s"}) {}

bool HealthReader::next(HealthRecord& r) {
  if (!csv_.next(row_)) return false;
  const auto& v = row_.values;
  r.t_ns = row_.t_ns;
  r.status = static_cast<int>(v[0]);
  r.nis = v[1];
  r.nis_dof = static_cast<int>(v[2]);
  r.last_accepted = v[3] != 0;
  r.accepted = std::llround(v[4]);
  r.rejected = std::llround(v[5]);
  r.isolated = std::llround(v[6]);
  r.cpu_s = v[7];
  return true;
}

std::vector<HealthRecord> readHealth(const std::string& path) {
  HealthReader reader(path);
  std::vector<HealthRecord> out;
  HealthRecord r;
  while (reader.next(r))
    out.push_back(r);
  return out;
}

std::optional<HealthRecord> lastHealth(const std::string& path) {
  HealthReader reader(path);
  std::optional<HealthRecord> last;
  HealthRecord r;
  while (reader.next(r))
    last = r;
  return last;
}

}  // namespace fusion::runlog
