#pragma once
// The accuracy table `fusion evaluate RUN` prints, by estimator: one parser for the tests that
// read it (the columns: estimator, epochs, hor_m, vert_m, vel_mps, att_deg, yaw_deg, NEES, ...).
#include <map>
#include <sstream>
#include <string>

namespace fusion::test {

struct EvaluateRow {
  long epochs = 0;
  double hor = 0, vert = 0, vel = 0, att = 0, yaw = 0, nees = 0;
};

inline std::map<std::string, EvaluateRow> parseEvaluateTable(const std::string& text) {
  std::map<std::string, EvaluateRow> out;
  std::istringstream in(text);
  std::string line;
  while (std::getline(in, line)) {
    std::istringstream ls(line);
    std::string name;
    EvaluateRow r;
    if (ls >> name >> r.epochs >> r.hor >> r.vert >> r.vel >> r.att >> r.yaw >> r.nees)
      out[name] = r;
  }
  return out;
}

}  // namespace fusion::test
