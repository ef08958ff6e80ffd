#pragma once
// The accuracy table `fusion evaluate RUN` prints, by estimator: one parser for the tests that
// read it (the columns: estimator, epochs, hor_m, vert_m, vel_mps, att_deg, yaw_deg, NEES, in95%,
// accepted, rejected, cpu_ms/s, N_pos, N_vel, N_att).
#include <map>
#include <sstream>
#include <string>

namespace fusion::test {

struct EvaluateRow {
  long epochs = 0;
  double hor = 0, vert = 0, vel = 0, att = 0, yaw = 0, nees = 0;
  double n_pos = 0, n_vel = 0, n_att = 0;  // mean NEES of the 3-dof blocks
};

inline std::map<std::string, EvaluateRow> parseEvaluateTable(const std::string& text) {
  std::map<std::string, EvaluateRow> out;
  std::istringstream in(text);
  std::string line;
  while (std::getline(in, line)) {
    std::istringstream ls(line);
    std::string name;
    EvaluateRow r;
    if (!(ls >> name >> r.epochs >> r.hor >> r.vert >> r.vel >> r.att >> r.yaw >> r.nees)) continue;
    std::string in95, accepted, rejected, cpu;
    ls >> in95 >> accepted >> rejected >> cpu >> r.n_pos >> r.n_vel >> r.n_att;
    out[name] = r;
  }
  return out;
}

}  // namespace fusion::test
