#pragma once
// `fusion convert`: a run folder's CSV files <-> one MCAP file (ros2 profile).
//   folder -> MCAP: imu/mag/gnss-form files (recognized by their columns: imu.csv, mag.csv,
//     gnss.csv, sync_imu.csv ...) become the project's Imu, MagneticField and GnssFix messages on
//     /<vehicle>/<file stem>; nav_<estimator>.csv NavState on /<vehicle>/<estimator>/nav (header
//     source <estimator>); heading_<name>.csv Heading on /<vehicle>/<name>/heading; with the ROS 2
//     view of the recorder (mcap_log.hpp). Every other file of the folder (truth.csv, faults.csv,
//     health_*.csv, launch.yaml, scenarios, ...) is an attachment, so that nothing is lost.
//   MCAP -> folder: the project's Imu, MagneticField, GnssFix channels become <stem>.csv (stem:
//     the topic below /<vehicle>/, '/' -> '_'), NavState estimates nav_<source>.csv, Heading
//     heading_<source>.csv, FilterHealth health_<source>.csv, GnssRaw <stem>.csv (a row per
//     satellite); attachments become files again. The ROS 2 view (/ros/...) and the
//     synchronizer's batches (the sensor topics merged) are not written, each said.
// Folder -> MCAP -> folder gives the same files, byte for byte (tests/mcap_interop/convert.sh).
#include <string>
#include <vector>

namespace fusion::app {

struct ConvertOptions {
  std::string in, out;
  std::string vehicle;  // folder -> MCAP: topics' prefix (default: launch.yaml's vehicle)
  std::string compression = "zstd";
  bool ros2_view = true;
  bool force = false;  // replace an existing output
};

/// What was converted: one line per file or channel, and what was left out (and why).
struct ConvertReport {
  std::vector<std::string> lines, skipped;
  std::string format() const;
};

/// Throws std::runtime_error naming what is wrong (no such input, an output that exists, a
/// malformed CSV row with its file and line).
ConvertReport convert(const ConvertOptions& o);

}  // namespace fusion::app
