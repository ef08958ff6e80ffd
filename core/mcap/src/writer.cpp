#include "fusion/mcap/writer.hpp"

#include <algorithm>
#include <cerrno>
#include <cstring>
#include <stdexcept>

#include "bytes.hpp"
#include "codec.hpp"
#include "crc32.hpp"

namespace fusion::mcap {

namespace {
std::string recordBytes(Opcode op, const std::string& body) {
  std::string r;
  Out o{r};
  o.u(static_cast<uint8_t>(op));
  o.u(static_cast<uint64_t>(body.size()));
  r.append(body);
  return r;
}
std::string schemaBody(const Schema& s) {
  std::string b;
  Out o{b};
  o.u(s.id);
  o.str(s.name);
  o.str(s.encoding);
  o.str(s.data);
  return b;
}
std::string channelBody(const Channel& c) {
  std::string b;
  Out o{b};
  o.u(c.id);
  o.u(c.schema_id);
  o.str(c.topic);
  o.str(c.message_encoding);
  o.map(c.metadata);
  return b;
}
}  // namespace

Writer::Writer(const std::string& path, WriterOptions options) : path_(path), o_(options) {
  f_ = std::fopen(path.c_str(), "wb");
  if (!f_) throw std::runtime_error(path + ": cannot create: " + std::strerror(errno));
  std::string head(kMagic, sizeof kMagic);
  std::fwrite(head.data(), 1, head.size(), f_);
  crc_ = crc32(0, head.data(), head.size());
  offset_ = head.size();
  std::string h;
  Out o{h};
  o.str(o_.profile);
  o.str(o_.library);
  record(Opcode::kHeader, h);
}

Writer::~Writer() {
  try {
    close();
  } catch (...) {  // a destructor does not throw: close() explicitly to see the error
  }
}

void Writer::record(Opcode op, const std::string& body) {
  const std::string r = recordBytes(op, body);
  if (std::fwrite(r.data(), 1, r.size(), f_) != r.size())
    throw std::runtime_error(path_ + ": write failed: " + std::strerror(errno));
  crc_ = crc32(crc_, r.data(), r.size());
  if (in_summary_) summary_crc_ = crc32(summary_crc_, r.data(), r.size());
  offset_ += r.size();
}

uint16_t Writer::addSchema(const std::string& name, const std::string& encoding,
                           const std::string& data) {
  for (const auto& s : schemas_)
    if (s.name == name && s.encoding == encoding && s.data == data) return s.id;
  if (schemas_.size() >= 0xFFFE) throw std::runtime_error(path_ + ": too many schemas");
  Schema s{static_cast<uint16_t>(schemas_.size() + 1), name, encoding, data};
  // In the data section, before any chunk that uses it: a reader that streams meets it first.
  record(Opcode::kSchema, schemaBody(s));
  schemas_.push_back(s);
  return s.id;
}

uint16_t Writer::addChannel(uint16_t schema_id, const std::string& topic,
                            const std::string& message_encoding, const KeyValues& metadata) {
  if (channels_.size() >= 0xFFFF) throw std::runtime_error(path_ + ": too many channels");
  if (schema_id > schemas_.size())
    throw std::invalid_argument(path_ + ": channel " + topic + ": no schema " +
                                std::to_string(schema_id));
  Channel c{static_cast<uint16_t>(channels_.size()), schema_id, topic, message_encoding, metadata};
  record(Opcode::kChannel, channelBody(c));
  channels_.push_back(c);
  return c.id;
}

void Writer::write(uint16_t channel_id, uint32_t sequence, uint64_t log_time, uint64_t publish_time,
                   const void* data, std::size_t size) {
  if (closed_) throw std::logic_error(path_ + ": write after close");
  if (channel_id >= channels_.size())
    throw std::invalid_argument(path_ + ": no channel " + std::to_string(channel_id));
  if (chunk_index_.empty() || chunk_.empty()) chunk_start_ = chunk_end_ = log_time;
  chunk_start_ = std::min(chunk_start_, log_time);
  chunk_end_ = std::max(chunk_end_, log_time);
  chunk_index_[channel_id].push_back({log_time, chunk_.size()});
  Out o{chunk_};
  o.u(static_cast<uint8_t>(Opcode::kMessage));
  o.u(static_cast<uint64_t>(2 + 4 + 8 + 8 + size));
  o.u(channel_id);
  o.u(sequence);
  o.u(log_time);
  o.u(publish_time);
  chunk_.append(static_cast<const char*>(data), size);
  if (stats_.messages == 0) first_time_ = last_time_ = log_time;
  first_time_ = std::min(first_time_, log_time);
  last_time_ = std::max(last_time_, log_time);
  ++stats_.messages;
  ++channel_counts_[channel_id];
  if (chunk_.size() >= o_.chunk_bytes) closeChunk();
}

void Writer::closeChunk() {
  if (chunk_.empty()) return;
  ChunkIndex ci{};
  ci.start_time = chunk_start_;
  ci.end_time = chunk_end_;
  ci.offset = offset_;
  ci.uncompressed = chunk_.size();
  std::string body;
  Out o{body};
  o.u(chunk_start_);
  o.u(chunk_end_);
  o.u(static_cast<uint64_t>(chunk_.size()));
  o.u(crc32(0, chunk_.data(), chunk_.size()));
  o.str(toString(o_.compression));
  std::string packed;
  compress(o_.compression, chunk_, &packed, o_.zstd_level);
  ci.compressed = packed.size();
  o.u(static_cast<uint64_t>(packed.size()));
  body.append(packed);
  record(Opcode::kChunk, body);
  ci.length = offset_ - ci.offset;
  const uint64_t index_start = offset_;
  for (const auto& [channel, entries] : chunk_index_) {
    ci.index_offsets[channel] = offset_;
    std::string m;
    Out mo{m};
    mo.u(channel);
    mo.u(static_cast<uint32_t>(entries.size() * 16));
    for (const auto& [t, at] : entries) {
      mo.u(t);
      mo.u(at);
    }
    record(Opcode::kMessageIndex, m);
  }
  ci.index_length = offset_ - index_start;
  chunks_.push_back(ci);
  stats_.chunks++;
  stats_.uncompressed_bytes += ci.uncompressed;
  stats_.compressed_bytes += ci.compressed;
  chunk_.clear();
  chunk_index_.clear();
}

void Writer::addAttachment(const Attachment& a) {
  closeChunk();  // attachments never go inside a chunk
  std::string b;
  Out o{b};
  o.u(a.log_time);
  o.u(a.create_time);
  o.str(a.name);
  o.str(a.media_type);
  o.u(static_cast<uint64_t>(a.data.size()));
  b.append(a.data);
  o.u(crc32(0, b.data(), b.size()));
  const uint64_t at = offset_;
  record(Opcode::kAttachment, b);
  attachments_.push_back(
      {at, offset_ - at, a.name, a.media_type, a.log_time, a.create_time, a.data.size()});
}

void Writer::addMetadata(const Metadata& m) {
  closeChunk();
  std::string b;
  Out o{b};
  o.str(m.name);
  o.map(m.values);
  const uint64_t at = offset_;
  record(Opcode::kMetadata, b);
  metadata_.push_back({at, offset_ - at, m.name, "", 0, 0, 0});
}

void Writer::flush() {
  if (closed_) return;
  closeChunk();
  std::fflush(f_);
}

WriterStats Writer::close() {
  if (closed_) return stats_;
  closed_ = true;
  closeChunk();
  {
    std::string b;
    Out o{b};
    o.u(crc_);
    record(Opcode::kDataEnd, b);
  }
  // The summary: each group one opcode, its offset noted for the Summary Offset records.
  const uint64_t summary_start = offset_;
  in_summary_ = true;
  std::vector<std::tuple<Opcode, uint64_t, uint64_t>> groups;
  auto group = [&](Opcode op, const std::vector<std::string>& bodies) {
    if (bodies.empty()) return;
    const uint64_t start = offset_;
    for (const auto& b : bodies)
      record(op, b);
    groups.emplace_back(op, start, offset_ - start);
  };
  std::vector<std::string> bodies;
  for (const auto& s : schemas_)
    bodies.push_back(schemaBody(s));
  group(Opcode::kSchema, bodies);
  bodies.clear();
  for (const auto& c : channels_)
    bodies.push_back(channelBody(c));
  group(Opcode::kChannel, bodies);
  {
    std::string b;
    Out o{b};
    o.u(stats_.messages);
    o.u(static_cast<uint16_t>(schemas_.size()));
    o.u(static_cast<uint32_t>(channels_.size()));
    o.u(static_cast<uint32_t>(attachments_.size()));
    o.u(static_cast<uint32_t>(metadata_.size()));
    o.u(static_cast<uint32_t>(chunks_.size()));
    o.u(first_time_);
    o.u(last_time_);
    std::string counts;
    Out co{counts};
    for (const auto& [ch, n] : channel_counts_) {
      co.u(ch);
      co.u(n);
    }
    o.str(counts);
    group(Opcode::kStatistics, {b});
  }
  bodies.clear();
  for (const auto& ci : chunks_) {
    std::string b;
    Out o{b};
    o.u(ci.start_time);
    o.u(ci.end_time);
    o.u(ci.offset);
    o.u(ci.length);
    std::string offsets;
    Out oo{offsets};
    for (const auto& [ch, at] : ci.index_offsets) {
      oo.u(ch);
      oo.u(at);
    }
    o.str(offsets);
    o.u(ci.index_length);
    o.str(toString(o_.compression));
    o.u(ci.compressed);
    o.u(ci.uncompressed);
    bodies.push_back(b);
  }
  group(Opcode::kChunkIndex, bodies);
  bodies.clear();
  for (const auto& a : attachments_) {
    std::string b;
    Out o{b};
    o.u(a.offset);
    o.u(a.length);
    o.u(a.log_time);
    o.u(a.create_time);
    o.u(a.data_size);
    o.str(a.name);
    o.str(a.media_type);
    bodies.push_back(b);
  }
  group(Opcode::kAttachmentIndex, bodies);
  bodies.clear();
  for (const auto& m : metadata_) {
    std::string b;
    Out o{b};
    o.u(m.offset);
    o.u(m.length);
    o.str(m.name);
    bodies.push_back(b);
  }
  group(Opcode::kMetadataIndex, bodies);
  const uint64_t offsets_start = offset_;
  for (const auto& [op, start, length] : groups) {
    std::string b;
    Out o{b};
    o.u(static_cast<uint8_t>(op));
    o.u(start);
    o.u(length);
    record(Opcode::kSummaryOffset, b);
  }
  // The footer's CRC covers the summary and summary offsets, then the footer up to its CRC.
  std::string footer;
  {
    Out o{footer};
    o.u(static_cast<uint8_t>(Opcode::kFooter));
    o.u(static_cast<uint64_t>(8 + 8 + 4));
    o.u(summary_start);
    o.u(offsets_start);
  }
  const uint32_t summary_crc = crc32(summary_crc_, footer.data(), footer.size());
  Out{footer}.u(summary_crc);
  footer.append(kMagic, sizeof kMagic);
  if (std::fwrite(footer.data(), 1, footer.size(), f_) != footer.size() || std::fclose(f_) != 0) {
    f_ = nullptr;
    throw std::runtime_error(path_ + ": write failed: " + std::strerror(errno));
  }
  f_ = nullptr;
  offset_ += footer.size();
  stats_.bytes = offset_;
  return stats_;
}

}  // namespace fusion::mcap
