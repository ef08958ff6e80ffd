#include "mcap_rows.hpp"

#include <algorithm>
#include <cmath>

#include "fusion/sensorlog/csv.hpp"
#include "log_rows.hpp"

namespace fusion::components {

namespace {

const std::vector<std::string>& columnsOf(const std::string& type) {
  using runtime::WireTraits;
  if (type == WireTraits<msg::Imu>::name) return logrows::kImuCols;
  if (type == WireTraits<msg::MagneticField>::name) return logrows::kMagCols;
  if (type == WireTraits<msg::GnssFix>::name) return logrows::kGnssCols;
  throw std::invalid_argument("McapRows: no sensor-log form for " + type);
}

template <class T>
bool rowOf(const void* s, int64_t* stamp, std::vector<double>* row) {
  const auto& m = *static_cast<const T*>(s);
  *stamp = m.header().stamp_ns();
  *row = logrows::row(m);
  return true;
}

}  // namespace

McapRows::McapRows(std::unique_ptr<McapTopics> topics, const std::vector<std::string>& fields,
                   const std::map<std::string, std::string>& columns, int64_t time_offset_ns)
    : topics_(std::move(topics)), time_offset_ns_(time_offset_ns) {
  const auto& cols = columnsOf(topics_->typeOf(0));
  for (const auto& f : fields) {
    const auto it = std::find(cols.begin(), cols.end(), columns.at(f));
    index_.push_back(it == cols.end() ? -1 : static_cast<int>(it - cols.begin()));
  }
  where_ = topics_->file();
}

bool McapRows::next(int64_t& t_ns, std::vector<double>& values) {
  McapTopics::Message m;
  if (!topics_->next(&m)) return false;
  where_ = topics_->where(m);
  if (!m.sample) throw sensorlog::LogFormatError(where_, 0, 0, "", "does not decode as " + *m.type);
  using runtime::WireTraits;
  int64_t stamp = 0;
  std::vector<double> row;
  if (*m.type == WireTraits<msg::Imu>::name)
    rowOf<msg::Imu>(m.sample, &stamp, &row);
  else if (*m.type == WireTraits<msg::MagneticField>::name)
    rowOf<msg::MagneticField>(m.sample, &stamp, &row);
  else
    rowOf<msg::GnssFix>(m.sample, &stamp, &row);
  t_ns = stamp + time_offset_ns_;
  values.resize(index_.size());
  for (std::size_t i = 0; i < index_.size(); ++i)
    values[i] = index_[i] < 0 ? NAN : row[static_cast<std::size_t>(index_[i])];
  return true;
}

}  // namespace fusion::components
