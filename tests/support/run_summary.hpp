#pragma once
// The end-of-run summary a node logs for one component, parsed: "inputs refused or dropped over
// the run: sync: imu_rejected_not_finite 17000, imu_far_future 3" -> {name: count}.
#include <map>
#include <regex>
#include <string>

namespace fusion::test {

inline std::map<std::string, long> runSummary(const std::string& log, const std::string& instance) {
  std::map<std::string, long> out;
  const std::regex line("inputs refused or dropped over the run: " + instance + ": ([^\n]*)");
  std::smatch m;
  if (!std::regex_search(log, m, line)) return out;
  const std::regex item("([a-z_]+) ([0-9]+)");
  const std::string items = m[1].str();
  for (auto it = std::sregex_iterator(items.begin(), items.end(), item);
       it != std::sregex_iterator(); ++it)
    out[(*it)[1].str()] = std::stol((*it)[2].str());
  return out;
}

}  // namespace fusion::test
