#pragma once
// The project's own messages of one MCAP topic (fusion/msg/Imu, MagneticField, GnssFix: what
// the recorder's run.mcap holds) as the rows of their sensor-log file (log_rows): a replay
// driver reads them through the same code, checks and field mapping as the CSV file, so a run
// replayed from its run.mcap gives the estimates of its CSV replay. The time is the header's
// stamp plus the driver's stamp_offset_s.
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "fusion/sensorlog/row_source.hpp"
#include "mcap_topics.hpp"

namespace fusion::components {

class McapRows : public sensorlog::RowSource {
 public:
  /// `fields` in the driver's order, each read from the sensor-log column `columns.at(field)`
  /// (optional ones may be absent: NaN).
  McapRows(std::unique_ptr<McapTopics> topics, const std::vector<std::string>& fields,
           const std::map<std::string, std::string>& columns, int64_t time_offset_ns);
  bool next(int64_t& t_ns, std::vector<double>& values) override;
  std::string where() const override { return where_; }

 private:
  std::unique_ptr<McapTopics> topics_;
  std::vector<int> index_;  // field -> position in the message's row, -1 when absent
  int64_t time_offset_ns_;
  std::string where_;
};

}  // namespace fusion::components
