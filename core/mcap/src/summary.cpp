#include "fusion/mcap/summary.hpp"

#include <algorithm>
#include <cstdio>
#include <ctime>
#include <map>

namespace fusion::mcap {

FileSummary summarize(const std::string& path) {
  Reader r(path);
  FileSummary s;
  s.path = path;
  s.bytes = r.fileSize();
  std::map<uint16_t, ChannelSummary> by_id;
  MessageView m;
  while (r.next(&m)) {
    auto& c = by_id[m.channel_id];
    if (c.messages == 0 || m.log_time < c.first_log_time) c.first_log_time = m.log_time;
    c.last_log_time = std::max(c.last_log_time, m.log_time);
    ++c.messages;
    if (s.messages == 0 || m.log_time < s.first_log_time) s.first_log_time = m.log_time;
    s.last_log_time = std::max(s.last_log_time, m.log_time);
    ++s.messages;
  }
  for (const auto& [id, ch] : r.channels()) {
    auto& c = by_id[id];
    c.channel = ch;
    if (const Schema* sc = r.schemaOf(ch)) {
      c.schema_name = sc->name;
      c.schema_encoding = sc->encoding;
    }
  }
  for (auto& [id, c] : by_id)
    s.channels.push_back(std::move(c));
  s.profile = r.profile();
  s.library = r.library();
  s.counts = r.counts();
  for (const auto& a : r.attachments()) {
    s.attachment_sizes.push_back(a.data.size());
    s.attachments.push_back({a.log_time, a.create_time, a.name, a.media_type, ""});
  }
  s.metadata = r.metadata();
  s.issues = r.issues();
  return s;
}

namespace {

std::string bytesText(uint64_t b) {
  char buf[32];
  if (b < 10'000)
    std::snprintf(buf, sizeof buf, "%llu B", static_cast<unsigned long long>(b));
  else if (b < 10'000'000)
    std::snprintf(buf, sizeof buf, "%.1f kB", static_cast<double>(b) / 1e3);
  else
    std::snprintf(buf, sizeof buf, "%.1f MB", static_cast<double>(b) / 1e6);
  return buf;
}

// A time: seconds of the file's own time base, and the UTC date when it looks like Unix time.
std::string timeText(uint64_t ns) {
  char buf[64];
  if (ns > 946'684'800'000'000'000ull) {  // after 2000-01-01: Unix time
    const std::time_t t = static_cast<std::time_t>(ns / 1'000'000'000ull);
    std::tm tm{};
    gmtime_r(&t, &tm);
    char date[32];
    std::strftime(date, sizeof date, "%Y-%m-%dT%H:%M:%S", &tm);
    std::snprintf(buf, sizeof buf, "%s.%03lluZ", date,
                  static_cast<unsigned long long>((ns / 1'000'000ull) % 1000));
  } else {
    std::snprintf(buf, sizeof buf, "%.6f s", static_cast<double>(ns) * 1e-9);
  }
  return buf;
}

}  // namespace

std::string formatSummary(const FileSummary& s) {
  std::string out;
  char line[512];
  std::snprintf(line, sizeof line, "file:        %s (%s)\nprofile:     %s\nlibrary:     %s\n",
                s.path.c_str(), bytesText(s.bytes).c_str(),
                s.profile.empty() ? "(none)" : s.profile.c_str(), s.library.c_str());
  out += line;
  const auto& c = s.counts;
  std::string shape = c.footer ? "complete" : "cut short (no footer)";
  if (c.footer)
    shape += c.summary ? std::string(", summary with ") + (c.statistics ? "statistics, " : "") +
                             std::to_string(c.chunk_indexes) + " chunk index(es)"
                       : ", no summary (viewers must scan it)";
  if (c.chunks > 0) shape += c.message_indexes > 0 ? ", message indexes" : ", no message indexes";
  out += "structure:   " + shape + "\n";
  if (s.messages > 0) {
    std::snprintf(line, sizeof line, "time:        %s .. %s (%.3f s)\n",
                  timeText(s.first_log_time).c_str(), timeText(s.last_log_time).c_str(),
                  static_cast<double>(s.last_log_time - s.first_log_time) * 1e-9);
    out += line;
  }
  std::string comp;
  for (const auto& [name, n] : c.chunks_by_compression)
    comp += (comp.empty() ? "" : ", ") + (name.empty() ? std::string("none") : name) + " " +
            std::to_string(n);
  std::snprintf(line, sizeof line, "chunks:      %llu%s%s%s\n",
                static_cast<unsigned long long>(c.chunks), comp.empty() ? "" : " (", comp.c_str(),
                comp.empty() ? "" : ")");
  out += line;
  if (c.chunk_uncompressed_bytes > 0) {
    std::snprintf(line, sizeof line, "             %s of records in %s (%.0f %%)\n",
                  bytesText(c.chunk_uncompressed_bytes).c_str(), bytesText(c.chunk_bytes).c_str(),
                  100.0 * static_cast<double>(c.chunk_bytes) /
                      static_cast<double>(c.chunk_uncompressed_bytes));
    out += line;
  }
  if (c.chunks_skipped > 0) {
    std::snprintf(line, sizeof line, "             %llu chunk(s) skipped (see the problems)\n",
                  static_cast<unsigned long long>(c.chunks_skipped));
    out += line;
  }
  std::snprintf(line, sizeof line, "messages:    %llu\nchannels:    %zu\n",
                static_cast<unsigned long long>(s.messages), s.channels.size());
  out += line;
  std::snprintf(line, sizeof line, "  %4s  %-36s %9s %9s  %s\n", "id", "topic", "messages",
                "rate Hz", "schema (encoding)");
  out += line;
  for (const auto& ch : s.channels) {
    const double span = static_cast<double>(ch.last_log_time - ch.first_log_time) * 1e-9;
    char rate[16] = "-";
    if (ch.messages > 1 && span > 0)
      std::snprintf(rate, sizeof rate, "%.2f", static_cast<double>(ch.messages - 1) / span);
    const std::string schema =
        ch.schema_name.empty()
            ? "(no schema)"
            : ch.schema_name + " (" + ch.schema_encoding + ", " + ch.channel.message_encoding + ")";
    std::snprintf(line, sizeof line, "  %4u  %-36s %9llu %9s  %s\n", ch.channel.id,
                  ch.channel.topic.c_str(), static_cast<unsigned long long>(ch.messages), rate,
                  schema.c_str());
    out += line;
  }
  for (std::size_t i = 0; i < s.attachments.size(); ++i)
    out += "attachment:  " + s.attachments[i].name + " (" + s.attachments[i].media_type + ", " +
           bytesText(s.attachment_sizes[i]) + ")\n";
  for (const auto& m : s.metadata) {
    out += "metadata:    " + m.name + ":";
    for (const auto& [k, v] : m.values)
      out += " " + k + "=" + v;
    out += "\n";
  }
  return out;
}

}  // namespace fusion::mcap
