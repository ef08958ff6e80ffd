#include "convert.hpp"

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <map>
#include <memory>
#include <set>

#include "../../components/common/log_rows.hpp"
#include "../../components/common/mcap_log.hpp"
#include "fusion/mcap/reader.hpp"
#include "fusion/runlog/health.hpp"
#include "fusion/runlog/nav.hpp"
#include "fusion/runtime/qos.hpp"
#include "fusion/runtime/wire_schema.hpp"
#include "fusion/sensorlog/csv.hpp"

namespace fusion::app {

namespace fs = std::filesystem;
namespace lr = components::logrows;
using runtime::WireTraits;

std::string ConvertReport::format() const {
  std::string s;
  for (const auto& l : lines)
    s += l + "\n";
  for (const auto& l : skipped)
    s += "not converted: " + l + "\n";
  return s;
}

namespace {

std::string readText(const fs::path& p) {
  std::ifstream f(p, std::ios::binary);
  return std::string(std::istreambuf_iterator<char>(f), {});
}

// The header of a CSV file (its first line, split at commas).
std::vector<std::string> headerOf(const fs::path& p) {
  std::ifstream f(p);
  std::string line;
  std::getline(f, line);
  std::vector<std::string> cols;
  std::size_t at = 0;
  while (at <= line.size()) {
    const std::size_t c = line.find(',', at);
    cols.push_back(line.substr(at, c == std::string::npos ? std::string::npos : c - at));
    if (c == std::string::npos) break;
    at = c + 1;
  }
  return cols;
}

bool isForm(const std::vector<std::string>& header, const std::vector<std::string>& cols) {
  return header.size() == cols.size() + 1 && header[0] == "t_ns" &&
         std::equal(cols.begin(), cols.end(), header.begin() + 1);
}

std::string vehicleOf(const fs::path& folder) {
  std::ifstream f(folder / "launch.yaml");
  std::string line;
  while (std::getline(f, line))
    if (line.rfind("vehicle:", 0) == 0) {
      std::string v = line.substr(8);
      v.erase(0, v.find_first_not_of(" \"'"));
      v.erase(v.find_last_not_of(" \"'\r") + 1);
      return v;
    }
  return "";
}

// One CSV file's rows as messages of T on a topic.
template <class T>
long toMcap(components::McapLog& log, const fs::path& file, const std::vector<std::string>& cols,
            const std::string& topic, const std::string& source) {
  runtime::QosSettings qos = runtime::defaultQos(runtime::QosRole::kSensor);
  const std::size_t ch = log.addTopic(topic.substr(1), WireTraits<T>::name, qos);
  sensorlog::CsvReader in(file.string(), cols);
  sensorlog::Row r;
  long n = 0;
  T m;
  while (in.next(r)) {
    lr::fromRow(r.t_ns, r.values, &m);
    m.header().seq(static_cast<uint64_t>(n++));
    m.header().source(source);
    log.sample(ch, m)();
  }
  return n;
}

ConvertReport folderToMcap(const ConvertOptions& o) {
  ConvertReport rep;
  const fs::path in = o.in;
  std::string vehicle = o.vehicle.empty() ? vehicleOf(in) : o.vehicle;
  if (vehicle.empty()) vehicle = "run";
  mcap::Compression c = mcap::Compression::kZstd;
  if (!mcap::parseCompression(o.compression, &c))
    throw std::invalid_argument("--compression must be zstd, lz4 or none, got '" + o.compression +
                                "'");
  components::McapLog log(o.out, c, 1 << 20, o.ros2_view);
  log.metadata("fusion_run", {{"vehicle", vehicle},
                              {"run_folder", in.filename().string()},
                              {"converted_by", "fusion convert"}});
  std::vector<fs::path> files;
  for (const auto& e : fs::directory_iterator(in))
    if (e.is_regular_file()) files.push_back(e.path());
  std::sort(files.begin(), files.end());
  for (const auto& f : files) {
    const std::string name = f.filename().string(), stem = f.stem().string();
    const auto header = f.extension() == ".csv" ? headerOf(f) : std::vector<std::string>();
    const std::string base = "/" + vehicle + "/";
    long n = -1;
    std::string topic, type;
    if (isForm(header, lr::kImuCols)) {
      topic = base + stem;
      n = toMcap<msg::Imu>(log, f, lr::kImuCols, topic, stem);
      type = "fusion/msg/Imu";
    } else if (isForm(header, lr::kMagCols)) {
      topic = base + stem;
      n = toMcap<msg::MagneticField>(log, f, lr::kMagCols, topic, stem);
      type = "fusion/msg/MagneticField";
    } else if (isForm(header, lr::kGnssCols)) {
      topic = base + stem;
      n = toMcap<msg::GnssFix>(log, f, lr::kGnssCols, topic, stem);
      type = "fusion/msg/GnssFix";
    } else if (name.rfind("nav_", 0) == 0 && isForm(header, runlog::navColumns())) {
      topic = base + stem.substr(4) + "/nav";
      n = toMcap<msg::NavState>(log, f, runlog::navColumns(), topic, stem.substr(4));
      type = "fusion/msg/NavState";
    } else if (name.rfind("heading_", 0) == 0 && isForm(header, lr::kHeadingCols)) {
      topic = base + stem.substr(8) + "/heading";
      n = toMcap<msg::Heading>(log, f, lr::kHeadingCols, topic, stem.substr(8));
      type = "fusion/msg/Heading";
    }
    if (n < 0 && f.extension() == ".mcap") {
      rep.skipped.push_back(name + ": an MCAP file (the folder's own recording) is not nested");
      continue;
    }
    if (n >= 0) {
      rep.lines.push_back(name + " -> " + topic + " (" + type + ", " + std::to_string(n) +
                          " messages)");
    } else {
      const std::string media = f.extension() == ".csv"    ? "text/csv"
                                : f.extension() == ".yaml" ? "application/yaml"
                                                           : "application/octet-stream";
      log.attach(name, media, readText(f));
      rep.lines.push_back(name + " -> attachment (" + media + ")");
    }
  }
  const auto st = log.close();
  rep.lines.push_back("wrote " + o.out + ": " + std::to_string(st.messages) + " messages in " +
                      std::to_string(st.chunks) + " chunks, " + std::to_string(st.bytes) +
                      " bytes");
  return rep;
}

// MCAP -> folder: a CSV writer per output file, opened at its first row.
struct Files {
  fs::path dir;
  std::map<std::string, std::unique_ptr<sensorlog::CsvWriter>> open;
  std::map<std::string, long> rows;
  sensorlog::CsvWriter& get(const std::string& name, const std::vector<std::string>& cols) {
    auto& w = open[name];
    if (!w) w = std::make_unique<sensorlog::CsvWriter>((dir / name).string(), cols);
    return *w;
  }
  void write(const std::string& name, const std::vector<std::string>& cols, int64_t t,
             const std::vector<double>& v) {
    get(name, cols).write(t, v);
    ++rows[name];
  }
};

ConvertReport mcapToFolder(const ConvertOptions& o) {
  ConvertReport rep;
  fs::create_directories(o.out);
  Files out{o.out, {}, {}};
  mcap::Reader r(o.in);
  mcap::MessageView m;
  std::map<uint16_t, std::pair<std::string, std::shared_ptr<void>>> decoders;  // type, sample
  std::set<std::string> skipped;
  std::string prefix;  // "/<vehicle>/" of the first project topic
  auto stemOf = [&](const std::string& topic) {
    std::string t = topic;
    if (!prefix.empty() && t.rfind(prefix, 0) == 0)
      t = t.substr(prefix.size());
    else if (!t.empty() && t[0] == '/')
      t = t.substr(1);
    std::replace(t.begin(), t.end(), '/', '_');
    return t;
  };
  while (r.next(&m)) {
    const mcap::Channel& ch = r.channels().at(m.channel_id);
    auto it = decoders.find(m.channel_id);
    if (it == decoders.end()) {
      const mcap::Schema* s = r.schemaOf(ch);
      std::string type = s ? runtime::wireTypeOfSchema(s->name) : "";
      const bool own = type.rfind("fusion::msg::", 0) == 0;
      if (ch.topic.rfind("/ros/", 0) == 0 || !own || ch.message_encoding != "cdr" ||
          type == WireTraits<msg::SyncedBatch>::name ||
          type == WireTraits<msg::FusionCommand>::name ||
          type == WireTraits<msg::RawSensorSample>::name ||
          type == WireTraits<msg::Heartbeat>::name) {
        const std::string why =
            ch.topic.rfind("/ros/", 0) == 0 ? "the ROS 2 view of another topic"
            : !own ? std::string(s ? s->name : "no schema") + " has no sensor-log form"
            : type == WireTraits<msg::SyncedBatch>::name
                ? "the synchronizer's batches (its sensor topics merged)"
                : "no sensor-log form";
        skipped.insert(ch.topic + ": " + why);
        type.clear();
      } else if (prefix.empty()) {
        const std::size_t second = ch.topic.find('/', 1);
        if (second != std::string::npos) prefix = ch.topic.substr(0, second + 1);
      }
      it = decoders
               .emplace(m.channel_id,
                        std::make_pair(type, type.empty() ? nullptr : runtime::newSample(type)))
               .first;
    }
    const auto& [type, sample] = it->second;
    if (type.empty()) continue;
    if (!runtime::deserializeSample(type, m.data, m.size, sample.get()))
      throw std::runtime_error(o.in + ": " + ch.topic + ": a message at byte " +
                               std::to_string(m.offset) + " does not decode as " + type);
    const void* p = sample.get();
    if (type == WireTraits<msg::Imu>::name) {
      const auto& s = *static_cast<const msg::Imu*>(p);
      out.write(stemOf(ch.topic) + ".csv", lr::kImuCols, s.header().stamp_ns(), lr::row(s));
    } else if (type == WireTraits<msg::MagneticField>::name) {
      const auto& s = *static_cast<const msg::MagneticField*>(p);
      out.write(stemOf(ch.topic) + ".csv", lr::kMagCols, s.header().stamp_ns(), lr::row(s));
    } else if (type == WireTraits<msg::GnssFix>::name) {
      const auto& s = *static_cast<const msg::GnssFix*>(p);
      out.write(stemOf(ch.topic) + ".csv", lr::kGnssCols, s.header().stamp_ns(), lr::row(s));
    } else if (type == WireTraits<msg::GnssRaw>::name) {
      const auto& s = *static_cast<const msg::GnssRaw*>(p);
      for (const auto& sat : s.satellites())
        out.write(stemOf(ch.topic) + ".csv", lr::kGnssRawCols, s.header().stamp_ns(),
                  lr::row(s, sat));
    } else if (type == WireTraits<msg::NavState>::name) {
      const auto& s = *static_cast<const msg::NavState*>(p);
      if (s.status() == 0)  // an estimate; a "no estimate" marker has no row
        out.write("nav_" + s.header().source() + ".csv", runlog::navColumns(),
                  s.header().stamp_ns(), lr::row(s));
    } else if (type == WireTraits<msg::Heading>::name) {
      const auto& s = *static_cast<const msg::Heading*>(p);
      out.write("heading_" + s.header().source() + ".csv", lr::kHeadingCols, s.header().stamp_ns(),
                lr::row(s));
    } else if (type == WireTraits<msg::FilterHealth>::name) {
      const auto& s = *static_cast<const msg::FilterHealth*>(p);
      out.write("health_" + s.header().source() + ".csv", runlog::healthColumns(),
                s.header().stamp_ns(), lr::row(s));
    }
  }
  for (auto& [name, w] : out.open)
    w->flush();
  for (const auto& [name, n] : out.rows)
    rep.lines.push_back(name + ": " + std::to_string(n) + " rows");
  for (const auto& a : r.attachments()) {
    const fs::path name = fs::path(a.name).filename();  // never a path out of the folder
    if (name.empty() || name == "." || name == "..") continue;
    if (out.open.count(name.string())) {
      rep.skipped.push_back("attachment " + a.name + ": a channel wrote that file");
      continue;
    }
    std::ofstream(fs::path(o.out) / name, std::ios::binary) << a.data;
    rep.lines.push_back(name.string() + ": from the attachment");
  }
  rep.skipped.assign(skipped.begin(), skipped.end());
  for (const auto& i : r.issues())
    rep.skipped.push_back(o.in + ": byte " + std::to_string(i.offset) + ": " + i.what);
  return rep;
}

}  // namespace

ConvertReport convert(const ConvertOptions& o) {
  if (!fs::exists(o.in)) throw std::runtime_error(o.in + ": no such file or folder");
  if (fs::exists(o.out) && !o.force && !(fs::is_directory(o.out) && fs::is_empty(o.out)))
    throw std::runtime_error(o.out + " exists (--force replaces it)");
  if (fs::is_directory(o.in)) {
    if (fs::is_directory(o.out))
      throw std::runtime_error(o.out + " is a folder: a run folder converts to an MCAP file");
    return folderToMcap(o);
  }
  if (fs::exists(o.out) && !fs::is_directory(o.out))
    throw std::runtime_error(o.out + " is a file: an MCAP file converts to a run folder");
  if (fs::exists(o.out) && o.force)
    for (const auto& e : fs::directory_iterator(o.out))
      if (e.path().extension() == ".csv") fs::remove(e.path());
  return mcapToFolder(o);
}

}  // namespace fusion::app
