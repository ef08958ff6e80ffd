#pragma once
// The recorder's description (recorder_spec.cpp), apart from the component itself.
#include <cstdint>
#include <filesystem>
#include <functional>
#include <map>
#include <string>
#include <vector>

#include "fusion/runtime/component.hpp"
#include "fusion/runtime/launch.hpp"

namespace fusion::components::recorder {

runtime::ComponentSpec describe();
/// The topics `record` names (resolved), or every published topic for "all".
std::vector<std::string> recordedTopics(const runtime::LaunchConfig& cfg, const std::string& inst);
/// record_period_s resolved: topic -> period in ns. Throws ConfigError for a period that is not
/// a number > 0, or a topic no component of `published` (topic -> binding) publishes.
std::map<std::string, int64_t> recordPeriods(
    const runtime::Params& p, const runtime::LaunchConfig& cfg, const std::string& name,
    const std::map<std::string, const runtime::TopicBinding*>& published);
/// A simulated run's files in `dir` (recorder_sim.cpp): each scenario as scenario_<instance>.yaml,
/// faults.csv, and truth.csv at truth_rate_hz (0: none), each added to *written. truth.csv
/// simulates the whole IMU stream again (its biases), a few tenths of a second at 1 kHz: it is
/// not written here but returned in *truth (empty: none), for the caller to run beside the run.
/// Returns a warning, or "".
std::string writeSimulationFiles(const runtime::LaunchConfig& cfg, const std::filesystem::path& dir,
                                 double truth_rate_hz, std::vector<std::filesystem::path>* written,
                                 std::function<void()>* truth);

}  // namespace fusion::components::recorder
