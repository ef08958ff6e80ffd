// A simulated run's files in the run folder: every simulated component's scenario, the injected
// faults and outages (faults.csv) and the truth (truth.csv), in fusion::runlog's formats.
#include <algorithm>
#include <variant>

#include "fusion/runlog/faults.hpp"
#include "fusion/runlog/truth.hpp"
#include "fusion/scenario/scenario.hpp"
#include "recorder_spec.hpp"

namespace fusion::components::recorder {
namespace {

// truth.csv at the IMU's sample times, every k-th one for truth_rate_hz.
void writeTruth(const scenario::Scenario& sc, double rate_hz, const std::filesystem::path& dir) {
  sim::ImuSim imu(sc.trajectory, sc.imu);
  const int64_t every_k =
      std::max<int64_t>(1, std::llround(1e9 / rate_hz / static_cast<double>(imu.periodNs())));
  runlog::TruthWriter w((dir / "truth.csv").string());
  sim::ImuSample s;
  sim::TruthState t;
  for (int64_t k = 0; imu.next(s, &t); ++k) {
    if (k % every_k) continue;
    w.write({t.t_ns, t.pos, t.v_n, t.q_nb, t.euler, imu.gyroBiasBody(), imu.accelBiasBody()});
  }
}

}  // namespace

// Every simulated component's scenario goes into the run folder, with its injected faults and
// outages in faults.csv (t_ns, end_ns, sensor, kind, detail) and its truth in truth.csv.
std::string writeSimulationFiles(const runtime::LaunchConfig& cfg, const std::filesystem::path& dir,
                                 double truth_rate_hz, std::vector<std::filesystem::path>* written,
                                 std::function<void()>* truth) {
  std::vector<std::string> seen;
  std::vector<runlog::FaultRecord> faults;
  for (const auto& [inst, cc] : cfg.components) {
    const auto it = cc.params.all().find("scenario");
    if (it == cc.params.all().end()) continue;
    const auto* path = std::get_if<std::string>(&it->second);
    if (!path || path->empty() || std::find(seen.begin(), seen.end(), *path) != seen.end())
      continue;
    seen.push_back(*path);
    std::filesystem::copy_file(*path, dir / ("scenario_" + inst + ".yaml"),
                               std::filesystem::copy_options::overwrite_existing);
    written->push_back(dir / ("scenario_" + inst + ".yaml"));
    const scenario::Scenario sc = scenario::loadScenarioFile(*path);
    for (auto v :
         {sim::ImuSim(sc.trajectory, sc.imu).faults(), sim::MagSim(sc.trajectory, sc.mag).faults(),
          sim::GnssSim(sc.trajectory, sc.gnss).faults()})
      for (const auto& e : v)
        faults.push_back({e.start_ns, e.end_ns, e.sensor, e.kind, e.detail});
    if (seen.size() == 1 && truth_rate_hz > 0)
      *truth = [sc, truth_rate_hz, dir] { writeTruth(sc, truth_rate_hz, dir); };
  }
  if (seen.empty()) return "";
  runlog::writeFaults((dir / "faults.csv").string(), std::move(faults));
  written->push_back(dir / "faults.csv");
  return seen.size() > 1 ? "several scenarios in one launch file: truth.csv is from " + seen[0]
                         : "";
}

}  // namespace fusion::components::recorder
