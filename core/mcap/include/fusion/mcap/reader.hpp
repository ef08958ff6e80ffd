#pragma once
// An MCAP reader that streams any MCAP file in file order (chunked or not, compressed with zstd
// or lz4 or not, with or without message indexes and summary) and loses nothing readable: what
// it cannot read is an issue with its byte offset, and reading goes on past it where it can —
//   a file cut short (no footer): every whole record up to the cut, then an issue at the cut;
//   a chunk whose CRC does not match, or that does not decompress: skipped, counted, named;
//   an unknown compression: the chunk skipped, named;
//   a record whose length runs past the end of the file: the file is cut there.
// Memory is bounded by the largest record (ReaderOptions::max_record_bytes), never the file.
#include <cstdint>
#include <cstdio>
#include <map>
#include <string>
#include <vector>

#include "fusion/mcap/records.hpp"

namespace fusion::mcap {

struct ReaderOptions {
  /// A record (or a chunk's uncompressed records) larger than this is skipped as an issue.
  std::size_t max_record_bytes = std::size_t{512} << 20;
};

struct ReadIssue {
  uint64_t offset = 0;  // of the record it concerns (or of the cut)
  std::string what;
};

/// What a whole pass saw (the reader's counters, for `fusion mcap info` and the tests).
struct ReadCounts {
  uint64_t messages = 0;
  uint64_t chunks = 0, chunks_skipped = 0;
  std::map<std::string, uint64_t> chunks_by_compression;  // "" = uncompressed
  uint64_t chunk_bytes = 0, chunk_uncompressed_bytes = 0;
  uint64_t message_indexes = 0, chunk_indexes = 0;
  bool data_end = false, statistics = false, summary = false, footer = false;
};

class Reader {
 public:
  /// Opens `path`; throws std::runtime_error naming it when it cannot be read or does not start
  /// with the MCAP magic.
  explicit Reader(const std::string& path, ReaderOptions options = {});
  /// Reads an MCAP held in memory (`name` in messages); the bytes must outlive the reader.
  Reader(const void* data, std::size_t size, const std::string& name, ReaderOptions options = {});
  ~Reader();
  Reader(const Reader&) = delete;
  Reader& operator=(const Reader&) = delete;

  /// The next message in file order (its data valid until the next call); false at the end of
  /// the data section, or where the file is cut.
  bool next(MessageView* m);

  const std::string& profile() const { return profile_; }
  const std::string& library() const { return library_; }
  const std::string& path() const { return path_; }
  uint64_t fileSize() const { return size_; }
  /// Schemas and channels met so far (all of them once next() returned false).
  const std::map<uint16_t, Schema>& schemas() const { return schemas_; }
  const std::map<uint16_t, Channel>& channels() const { return channels_; }
  const Schema* schemaOf(const Channel& c) const;
  const std::vector<Attachment>& attachments() const { return attachments_; }
  const std::vector<Metadata>& metadata() const { return metadata_; }
  const std::vector<ReadIssue>& issues() const { return issues_; }
  const ReadCounts& counts() const { return counts_; }

 private:
  void begin();                                                   // the magic and the header
  bool readRecord(uint8_t* op, std::string* body, uint64_t* at);  // false at EOF or a cut
  void handle(uint8_t op, const std::string& body, uint64_t at);  // anything but a message
  bool openChunk(const std::string& body, uint64_t at);
  // A Message record's fields into *m (its data pointing into p); false (an issue) when short.
  bool message(const uint8_t* p, std::size_t n, uint64_t at, const char* what, MessageView* m);
  void issue(uint64_t at, const std::string& what);
  void finish();  // after Data End: the summary and footer

  std::string path_;
  ReaderOptions o_;
  std::FILE* f_ = nullptr;
  uint64_t size_ = 0, pos_ = 0;
  std::string profile_, library_;
  std::map<uint16_t, Schema> schemas_;
  std::map<uint16_t, Channel> channels_;
  std::vector<Attachment> attachments_;
  std::vector<Metadata> metadata_;
  std::vector<ReadIssue> issues_;
  ReadCounts counts_;
  bool done_ = false;
  std::string record_;  // the current record's body
  std::string chunk_;   // the open chunk's uncompressed records
  std::size_t chunk_pos_ = 0;
  uint64_t chunk_at_ = 0;
  bool in_chunk_ = false;
  std::map<uint16_t, bool> unknown_channels_;  // warned once each
};

}  // namespace fusion::mcap
