#pragma once
// The scores of `fusion evaluate RUN`, by estimator: the tests call the library the CLI prints
// from (apps/fusion/evaluate.hpp, fusion_tools) and assert on its numbers, never on its text.
#include <map>
#include <string>

#include "evaluate.hpp"

namespace fusion::test {

struct EvaluateRow {
  long epochs = 0;
  double hor = 0, vert = 0, vel = 0, att = 0, yaw = 0, nees = 0;  // RMSE (m, m, m/s, deg, deg)
  double n_pos = 0, n_vel = 0, n_att = 0;                         // mean NEES of the 3-dof blocks
};

/// Every estimator's score (throws like `fusion evaluate`: a missing or malformed file).
inline std::map<std::string, EvaluateRow> evaluateScores(const std::string& run_dir,
                                                         double skip_s) {
  std::map<std::string, EvaluateRow> out;
  for (const auto& e : fusion::app::evaluate(run_dir, skip_s).estimators)
    out[e.name] = {e.epochs,  e.hor_m, e.vert_m,   e.vel_mps,  e.att_deg,
                   e.yaw_deg, e.nees,  e.nees_pos, e.nees_vel, e.nees_att};
  return out;
}

}  // namespace fusion::test
