#include "smooth.hpp"

#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <stdexcept>

#include "fusion/nav/ins_smoother.hpp"
#include "fusion/nav/rotation.hpp"
#include "fusion/runlog/nav.hpp"
#include "fusion/runlog/smoother.hpp"

namespace fusion::app {

namespace fs = std::filesystem;

namespace {

void writeNav(const fs::path& p, const std::vector<nav::NavEstimate>& est,
              const std::vector<nav::SmootherRecord>& rec) {
  runlog::NavWriter w(p.string());
  int64_t last = INT64_MIN;
  for (std::size_t k = 0; k < est.size(); ++k) {
    if (!rec[k].output || est[k].t_ns == last) continue;
    last = est[k].t_ns;
    w.write(runlog::navRecord(est[k]));
  }
}

}  // namespace

std::string smoothRun(const std::string& run_dir) {
  const fs::path dir(run_dir);
  if (!fs::is_directory(dir)) throw std::runtime_error(run_dir + ": not a run folder");
  std::ostringstream s;
  int n = 0;
  for (const auto& e : fs::directory_iterator(dir)) {
    const std::string fn = e.path().filename().string();
    if (fn.rfind("smoother_", 0) != 0 || e.path().extension() != ".bin") continue;
    const std::string name = fn.substr(9, fn.size() - 13);
    const auto rec = runlog::readSmootherRecords(e.path().string());
    std::vector<nav::NavEstimate> out;
    if (nav::smooth(rec, &out) != estimation::Status::kOk)
      throw std::runtime_error(e.path().string() +
                               ": a prior covariance is not positive definite (corrupt records)");
    const fs::path csv = dir / ("nav_" + name + "_smoothed.csv");
    writeNav(csv, out, rec);
    s << name << ": " << rec.size() << " records smoothed -> " << csv.string() << '\n';
    ++n;
  }
  if (n == 0)
    throw std::runtime_error(run_dir +
                             ": no smoother_<estimator>.bin (give an ins_filter smoother_file: "
                             "<run folder>/smoother_<name>.bin)");
  return s.str();
}

}  // namespace fusion::app
