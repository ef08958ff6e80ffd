#pragma once
// faults.csv of a simulated run (the recorder, from the scenario): every fault and outage the
// simulators inject, ordered by start. Header `t_ns,end_ns,sensor,kind,detail`:
//
//   t_ns end_ns   start and end of the fault, ns of sample time (integers; end >= start)
//   sensor        imu, mag or gnss
//   kind          outage (no samples), jump (GNSS position offset), ...: the simulator's name
//   detail        free text, the rest of the line (may be empty; e.g. "offset_ned_m=5 0 0")
//
// Not a numeric sensor-log file: fusion::sensorlog's reader does not take it.
#include <cstdint>
#include <string>
#include <vector>

namespace fusion::runlog {

struct FaultRecord {
  int64_t t_ns = 0, end_ns = 0;
  std::string sensor, kind, detail;
};

/// Writes the file (sorted by t_ns here, stable). Throws std::runtime_error naming the file when
/// it cannot be written, std::invalid_argument for a sensor or kind with a comma or a line
/// break, a detail with a line break, or end before start.
void writeFaults(const std::string& path, std::vector<FaultRecord> faults);

/// Reads the file. Throws sensorlog::LogFormatError with the file and line of a wrong header, a
/// short line, a bad integer, end before start, or start times going backwards.
std::vector<FaultRecord> readFaults(const std::string& path);

}  // namespace fusion::runlog
