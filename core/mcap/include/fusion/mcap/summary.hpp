#pragma once
// What an MCAP file holds, from one pass of the reader (`fusion mcap info`): its channels with
// schemas, message counts and time spans, its chunks and their compression, attachments,
// metadata, whether it is complete (Data End, summary, footer) and every issue by offset.
#include <cstdint>
#include <string>
#include <vector>

#include "fusion/mcap/reader.hpp"

namespace fusion::mcap {

struct ChannelSummary {
  Channel channel;
  std::string schema_name, schema_encoding;  // "" when the channel has no schema
  uint64_t messages = 0;
  uint64_t first_log_time = 0, last_log_time = 0;
};

struct FileSummary {
  std::string path, profile, library;
  uint64_t bytes = 0;
  std::vector<ChannelSummary> channels;  // by id
  uint64_t messages = 0, first_log_time = 0, last_log_time = 0;
  ReadCounts counts;
  std::vector<Attachment> attachments;  // data cleared: names, media types, log times
  std::vector<uint64_t> attachment_sizes;
  std::vector<Metadata> metadata;
  std::vector<ReadIssue> issues;
};

/// Reads the whole file; throws std::runtime_error when it is not an MCAP file at all.
FileSummary summarize(const std::string& path);
/// The summary as `fusion mcap info` prints it.
std::string formatSummary(const FileSummary& s);

}  // namespace fusion::mcap
