#pragma once
// Reading the golden data files under tests/data (FUSION_TEST_DATA_DIR).

#include <Eigen/Core>
#include <cstdio>
#include <fstream>
#include <map>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

namespace fusion::test {

/// A number in scientific notation for test reports (RecordProperty).
inline std::string sci(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.3e", v);
  return buf;
}

inline std::string dataPath(const std::string& relative) {
  return std::string(FUSION_TEST_DATA_DIR) + "/" + relative;
}

inline std::vector<double> splitNumbers(const std::string& line, char sep) {
  std::vector<double> out;
  std::stringstream ss(line);
  std::string cell;
  while (std::getline(ss, cell, sep)) {
    if (cell.empty()) continue;
    out.push_back(std::stod(cell));
  }
  return out;
}

/// Rows of a comma-separated file with one header line.
inline std::vector<std::vector<double>> readCsvRows(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw std::runtime_error("cannot open " + path);
  std::string line;
  std::getline(in, line);  // header
  std::vector<std::vector<double>> rows;
  while (std::getline(in, line))
    if (!line.empty()) rows.push_back(splitNumbers(line, ','));
  return rows;
}

/// Blocks "# NAME shape (r, c)" followed by r comma-separated rows.
inline std::map<std::string, Eigen::MatrixXd> readMatrixBlocks(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw std::runtime_error("cannot open " + path);
  std::map<std::string, Eigen::MatrixXd> blocks;
  std::string line;
  while (std::getline(in, line)) {
    if (line.rfind("# ", 0) != 0) continue;
    std::string name;
    int r = 0, c = 0;
    std::stringstream hs(line.substr(2));
    hs >> name;
    const auto open = line.find('('), comma = line.find(',', open), close = line.find(')');
    r = std::stoi(line.substr(open + 1, comma - open - 1));
    c = std::stoi(line.substr(comma + 1, close - comma - 1));
    Eigen::MatrixXd m(r, c);
    for (int i = 0; i < r; ++i) {
      std::getline(in, line);
      const auto v = splitNumbers(line, ',');
      if (static_cast<int>(v.size()) != c) throw std::runtime_error("bad row in block " + name);
      for (int j = 0; j < c; ++j)
        m(i, j) = v[j];
    }
    blocks[name] = m;
  }
  return blocks;
}

/// Numeric columns of the epoch lines of an RTKLIB .pos file (date and time dropped).
inline std::vector<std::vector<double>> readRtklibPos(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw std::runtime_error("cannot open " + path);
  std::vector<std::vector<double>> rows;
  std::string line;
  while (std::getline(in, line)) {
    if (line.empty() || line[0] == '%') continue;
    std::stringstream ss(line);
    std::string date, time;
    ss >> date >> time;
    std::vector<double> v;
    double x;
    while (ss >> x)
      v.push_back(x);
    rows.push_back(v);
  }
  return rows;
}

}  // namespace fusion::test
