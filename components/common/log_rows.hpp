#pragma once
// The sensor-log form of the wire types (log_rows.cpp): the columns of each message type's file
// and one message's values (docs/formats/sensor-log.md; nav and health in fusion::runlog's).
// The recorder writes them; a driver replaying the project's own messages from an MCAP file reads
// them back the way it reads the CSV files, so both replays are the same.
#include <cstdint>
#include <string>
#include <vector>

#include "fusion/runtime/wire_types.hpp"

namespace fusion::components::logrows {

extern const std::vector<std::string> kImuCols;
extern const std::vector<std::string> kMagCols;
extern const std::vector<std::string> kGnssCols;
extern const std::vector<std::string> kGnssRawCols;
extern const std::vector<std::string> kHeadingCols;

std::vector<double> row(const msg::Imu& m);
std::vector<double> row(const msg::MagneticField& m);
std::vector<double> row(const msg::GnssFix& m);
/// One satellite of a raw epoch (a row per satellite; t_ns repeats).
std::vector<double> row(const msg::GnssRaw& m, const msg::GnssSatellite& s);
/// nav_<publisher>.csv: what the NavState carries, NaN for what it does not.
std::vector<double> row(const msg::NavState& m);
std::vector<double> row(const msg::Heading& m);
std::vector<double> row(const msg::FilterHealth& m);

// The messages of rows (`fusion convert` from a run folder to MCAP): the inverse of row() for
// what a file holds; what it does not hold is zero (Imu and MagneticField covariances, the
// NavState's counters, the bias cross-covariances of its 15 x 15 covariance: its 9 x 9 block and
// the biases' variances come from the row). row(fromRow(row)) is the row again.
void fromRow(int64_t t_ns, const std::vector<double>& v, msg::Imu* m);
void fromRow(int64_t t_ns, const std::vector<double>& v, msg::MagneticField* m);
void fromRow(int64_t t_ns, const std::vector<double>& v, msg::GnssFix* m);
void fromRow(int64_t t_ns, const std::vector<double>& v, msg::NavState* m);
void fromRow(int64_t t_ns, const std::vector<double>& v, msg::Heading* m);

}  // namespace fusion::components::logrows
