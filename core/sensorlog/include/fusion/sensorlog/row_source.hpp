#pragma once
// A stream of timed rows of values, whatever holds them: a delimited text table (TableReader)
// or the messages of one MCAP topic (components/common/mcap_rows). The replay drivers read
// through it, so a sample has the same values and the same checks from every source.
#include <cstdint>
#include <string>
#include <vector>

namespace fusion::sensorlog {

class RowSource {
 public:
  virtual ~RowSource() = default;
  /// The next row; false at the end. Throws LogFormatError for a malformed row (the source
  /// stays usable: the next call reads the row after it).
  virtual bool next(int64_t& t_ns, std::vector<double>& values) = 0;
  /// Where the last row came from, for messages: "file:line", "file: /topic message 12".
  virtual std::string where() const = 0;
};

}  // namespace fusion::sensorlog
