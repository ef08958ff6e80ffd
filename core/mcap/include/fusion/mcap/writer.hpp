#pragma once
// An MCAP writer: messages go into chunks (compressed with zstd or lz4, or not), each chunk
// followed by its message indexes; close() writes the Data End record, the summary section
// (schemas, channels, statistics, chunk, attachment and metadata indexes, grouped by opcode),
// the summary offsets and the footer, so that viewers seek without scanning. Every CRC is filled.
// A file whose writer never closed (a killed process) still reads up to its last whole chunk:
// flush() writes the open chunk to disk.
#include <cstdint>
#include <cstdio>
#include <map>
#include <string>
#include <vector>

#include "fusion/mcap/records.hpp"

namespace fusion::mcap {

struct WriterOptions {
  std::string profile = "ros2";  // the header's profile ("" = none)
  std::string library = "fusion";
  Compression compression = Compression::kZstd;
  std::size_t chunk_bytes = 1 << 20;  // a chunk is closed once its records reach this size
  int zstd_level = 3;
};

/// What close() wrote (for the recorder's log and the tests).
struct WriterStats {
  uint64_t messages = 0, chunks = 0, bytes = 0;
  uint64_t uncompressed_bytes = 0, compressed_bytes = 0;  // of the chunks' records
};

class Writer {
 public:
  /// Creates (truncates) `path`; throws std::runtime_error naming it when it cannot.
  Writer(const std::string& path, WriterOptions options = {});
  ~Writer();  // closes, if close() was not called
  Writer(const Writer&) = delete;
  Writer& operator=(const Writer&) = delete;

  /// Returns the new schema's id (1, 2, ...): the same name, encoding and data give the same id.
  uint16_t addSchema(const std::string& name, const std::string& encoding, const std::string& data);
  /// Returns the new channel's id (0, 1, ...).
  uint16_t addChannel(uint16_t schema_id, const std::string& topic,
                      const std::string& message_encoding, const KeyValues& metadata = {});
  void write(uint16_t channel_id, uint32_t sequence, uint64_t log_time, uint64_t publish_time,
             const void* data, std::size_t size);
  void addAttachment(const Attachment& a);
  void addMetadata(const Metadata& m);
  /// Writes the open chunk (if any) and flushes the file.
  void flush();
  /// Finishes the file; further calls do nothing. Throws std::runtime_error on a write error.
  WriterStats close();
  const WriterStats& stats() const { return stats_; }

 private:
  struct ChunkIndex {
    uint64_t start_time, end_time, offset, length;
    std::map<uint16_t, uint64_t> index_offsets;
    uint64_t index_length;
    uint64_t compressed, uncompressed;
  };
  struct Indexed {  // an attachment's or metadata record's place, for the summary's index
    uint64_t offset, length;
    std::string name, media_type;
    uint64_t log_time, create_time, data_size;
  };
  void record(Opcode op, const std::string& body);  // to the file, CRC and offset kept
  void closeChunk();

  std::FILE* f_ = nullptr;
  std::string path_;
  WriterOptions o_;
  uint64_t offset_ = 0;
  uint32_t crc_ = 0;  // of every byte so far (the data section's, at Data End)
  bool in_summary_ = false;
  uint32_t summary_crc_ = 0;  // of the summary and summary offset sections so far
  bool closed_ = false;
  std::vector<Schema> schemas_;
  std::vector<Channel> channels_;
  // The open chunk: its records, message index entries per channel, time span.
  std::string chunk_;
  std::map<uint16_t, std::vector<std::pair<uint64_t, uint64_t>>> chunk_index_;
  uint64_t chunk_start_ = 0, chunk_end_ = 0;
  std::vector<ChunkIndex> chunks_;
  std::vector<Indexed> attachments_, metadata_;
  std::map<uint16_t, uint64_t> channel_counts_;
  uint64_t first_time_ = 0, last_time_ = 0;
  WriterStats stats_;
};

}  // namespace fusion::mcap
