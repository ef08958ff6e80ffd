#include "fusion/mcap/reader.hpp"

#include <cerrno>
#include <cstring>
#include <stdexcept>

#include "bytes.hpp"
#include "codec.hpp"
#include "crc32.hpp"

namespace fusion::mcap {

namespace {
constexpr std::size_t kRecordHead = 9;  // opcode u8 + length u64
}

Reader::Reader(const std::string& path, ReaderOptions options) : path_(path), o_(options) {
  f_ = std::fopen(path.c_str(), "rb");
  if (!f_) throw std::runtime_error(path + ": cannot open: " + std::strerror(errno));
  begin();
}

Reader::Reader(const void* data, std::size_t size, const std::string& name, ReaderOptions options)
    : path_(name), o_(options) {
  if (size == 0) throw std::runtime_error(name + ": not an MCAP file (it is empty)");
  f_ = fmemopen(const_cast<void*>(data), size, "rb");
  if (!f_) throw std::runtime_error(name + ": cannot read: " + std::strerror(errno));
  begin();
}

void Reader::begin() {
  const std::string& path = path_;
  std::fseek(f_, 0, SEEK_END);
  size_ = static_cast<uint64_t>(std::ftell(f_));
  std::fseek(f_, 0, SEEK_SET);
  char magic[sizeof kMagic];
  if (size_ < sizeof kMagic || std::fread(magic, 1, sizeof magic, f_) != sizeof magic ||
      std::memcmp(magic, kMagic, 5) != 0) {
    std::fclose(f_);
    f_ = nullptr;
    throw std::runtime_error(path + ": not an MCAP file (it does not start with the MCAP magic)");
  }
  if (magic[5] != '0') {
    std::fclose(f_);
    f_ = nullptr;
    throw std::runtime_error(path + ": MCAP major version '" + std::string(1, magic[5]) +
                             "', this reader knows '0'");
  }
  pos_ = sizeof kMagic;
  uint8_t op = 0;
  uint64_t at = 0;
  if (readRecord(&op, &record_, &at)) {
    if (op == static_cast<uint8_t>(Opcode::kHeader)) {
      try {
        In in{reinterpret_cast<const uint8_t*>(record_.data()), record_.size()};
        profile_ = in.str("the header's profile");
        library_ = in.str("the header's library");
      } catch (const Truncated& e) {
        issue(at, std::string("Header: ") + e.what());
      }
    } else {
      issue(at, "the first record is a " + opcodeName(op) + ", not a Header");
      handle(op, record_, at);
    }
  }
}

Reader::~Reader() {
  if (f_) std::fclose(f_);
}

void Reader::issue(uint64_t at, const std::string& what) {
  if (issues_.size() < 1000) issues_.push_back({at, what});
}

bool Reader::readRecord(uint8_t* op, std::string* body, uint64_t* at) {
  for (;;) {
    *at = pos_;
    if (pos_ == size_) {
      issue(pos_, "the file is cut short at byte " + std::to_string(pos_) +
                      ": no footer (read up to the cut)");
      return false;
    }
    uint8_t head[kRecordHead];
    if (size_ - pos_ < kRecordHead || std::fread(head, 1, kRecordHead, f_) != kRecordHead) {
      issue(pos_, "the file is cut short at byte " + std::to_string(pos_) +
                      " inside a record's opcode and length: no footer (read up to the cut)");
      pos_ = size_;
      return false;
    }
    In in{head, kRecordHead};
    *op = in.u<uint8_t>();
    const uint64_t len = in.u<uint64_t>();
    pos_ += kRecordHead;
    if (len > size_ - pos_) {
      issue(*at, opcodeName(*op) + " record at byte " + std::to_string(*at) + " claims " +
                     std::to_string(len) + " bytes, past the end of the file (" +
                     std::to_string(size_) + " bytes): the file is cut short there");
      pos_ = size_;
      return false;
    }
    if (len > o_.max_record_bytes) {
      issue(*at, opcodeName(*op) + " record at byte " + std::to_string(*at) + " of " +
                     std::to_string(len) + " bytes is larger than the reader's limit (" +
                     std::to_string(o_.max_record_bytes) + "): skipped");
      std::fseek(f_, static_cast<long>(len), SEEK_CUR);
      pos_ += len;
      if (*op == static_cast<uint8_t>(Opcode::kChunk)) ++counts_.chunks_skipped;
      continue;
    }
    body->resize(len);
    if (len > 0 && std::fread(body->data(), 1, len, f_) != len) {
      issue(*at, "read error at byte " + std::to_string(*at) + ": " + std::strerror(errno));
      pos_ = size_;
      return false;
    }
    pos_ += len;
    return true;
  }
}

const Schema* Reader::schemaOf(const Channel& c) const {
  const auto it = schemas_.find(c.schema_id);
  return it == schemas_.end() ? nullptr : &it->second;
}

void Reader::handle(uint8_t op, const std::string& body, uint64_t at) {
  In in{reinterpret_cast<const uint8_t*>(body.data()), body.size()};
  try {
    switch (static_cast<Opcode>(op)) {
      case Opcode::kSchema: {
        Schema s;
        s.id = in.u<uint16_t>("the schema id");
        s.name = in.str("the schema name");
        s.encoding = in.str("the schema encoding");
        s.data = in.str("the schema data");
        if (s.id == 0) break;  // invalid: ignored, as the specification says
        schemas_.emplace(s.id, std::move(s));
        break;
      }
      case Opcode::kChannel: {
        Channel c;
        c.id = in.u<uint16_t>("the channel id");
        c.schema_id = in.u<uint16_t>("the channel's schema id");
        c.topic = in.str("the channel topic");
        c.message_encoding = in.str("the message encoding");
        c.metadata = in.map("the channel metadata");
        channels_.emplace(c.id, std::move(c));
        break;
      }
      case Opcode::kAttachment: {
        Attachment a;
        a.log_time = in.u<uint64_t>();
        a.create_time = in.u<uint64_t>();
        a.name = in.str("the attachment name");
        a.media_type = in.str("the media type");
        a.data = in.bytes(in.u<uint64_t>("the attachment size"), "the attachment data");
        const std::size_t covered = in.at;
        const uint32_t crc = in.u<uint32_t>("the attachment CRC");
        if (crc != 0 && crc != crc32(0, body.data(), covered))
          issue(at, "Attachment '" + a.name + "' at byte " + std::to_string(at) +
                        ": CRC mismatch, skipped");
        else
          attachments_.push_back(std::move(a));
        break;
      }
      case Opcode::kMetadata: {
        Metadata m;
        m.name = in.str("the metadata name");
        m.values = in.map("the metadata");
        metadata_.push_back(std::move(m));
        break;
      }
      case Opcode::kMessageIndex:
        ++counts_.message_indexes;
        break;
      case Opcode::kChunkIndex:
        ++counts_.chunk_indexes;
        break;
      case Opcode::kStatistics:
        counts_.statistics = true;
        break;
      default:  // header, summary offsets, unknown opcodes (extensions): nothing to keep
        break;
    }
  } catch (const Truncated& e) {
    issue(at,
          opcodeName(op) + " record at byte " + std::to_string(at) + ": " + e.what() + ": skipped");
  }
}

bool Reader::openChunk(const std::string& body, uint64_t at) {
  ++counts_.chunks;
  In in{reinterpret_cast<const uint8_t*>(body.data()), body.size()};
  const std::string where = "Chunk at byte " + std::to_string(at);
  try {
    in.u<uint64_t>();  // message start and end times: the messages carry their own
    in.u<uint64_t>();
    const uint64_t size = in.u<uint64_t>("the uncompressed size");
    const uint32_t crc = in.u<uint32_t>("the uncompressed CRC");
    const std::string compression = in.str("the compression");
    const uint64_t n = in.u<uint64_t>("the records' length");
    in.need(n, "the records");
    Compression c;
    if (!parseCompression(compression, &c)) {
      issue(at, where + ": unknown compression '" + compression.substr(0, 40) +
                    "' (this reader knows zstd, lz4 and none): skipped");
      ++counts_.chunks_skipped;
      return false;
    }
    if (size > o_.max_record_bytes) {
      issue(at, where + ": " + std::to_string(size) +
                    " uncompressed bytes, larger than the reader's limit: skipped");
      ++counts_.chunks_skipped;
      return false;
    }
    const std::string error = decompress(c, in.p + in.at, n, size, &chunk_);
    if (!error.empty()) {
      issue(at, where + ": does not decompress (" + error + "): skipped");
      ++counts_.chunks_skipped;
      return false;
    }
    if (crc != 0 && crc32(0, chunk_.data(), chunk_.size()) != crc) {
      issue(at, where + ": CRC mismatch (its records are corrupt): skipped");
      ++counts_.chunks_skipped;
      return false;
    }
    ++counts_.chunks_by_compression[compression];
    counts_.chunk_bytes += n;
    counts_.chunk_uncompressed_bytes += size;
  } catch (const Truncated& e) {
    issue(at, where + ": " + e.what() + ": skipped");
    ++counts_.chunks_skipped;
    return false;
  }
  chunk_pos_ = 0;
  chunk_at_ = at;
  in_chunk_ = true;
  return true;
}

bool Reader::message(const uint8_t* p, std::size_t n, uint64_t at, const char* what,
                     MessageView* m) {
  In msg{p, n};
  try {
    m->channel_id = msg.u<uint16_t>("the channel id");
    m->sequence = msg.u<uint32_t>("the sequence");
    m->log_time = msg.u<uint64_t>("the log time");
    m->publish_time = msg.u<uint64_t>("the publish time");
  } catch (const Truncated& e) {
    issue(at, std::string(what) + " at byte " + std::to_string(at) + ": " + e.what() + ": skipped");
    return false;
  }
  m->data = p + msg.at;
  m->size = n - msg.at;
  m->offset = at;
  return true;
}

bool Reader::next(MessageView* m) {
  for (;;) {
    if (in_chunk_) {
      if (chunk_pos_ >= chunk_.size()) {
        in_chunk_ = false;
        continue;
      }
      const auto* p = reinterpret_cast<const uint8_t*>(chunk_.data());
      In in{p + chunk_pos_, chunk_.size() - chunk_pos_};
      uint8_t op = 0;
      uint64_t len = 0;
      try {
        op = in.u<uint8_t>();
        len = in.u<uint64_t>();
        in.need(len, "a record in the chunk");
      } catch (const Truncated& e) {
        issue(chunk_at_, "Chunk at byte " + std::to_string(chunk_at_) + ": a record at " +
                             std::to_string(chunk_pos_) + " of its records is cut short (" +
                             e.what() + "): the rest of the chunk is skipped");
        in_chunk_ = false;
        continue;
      }
      const std::size_t body = chunk_pos_ + kRecordHead;
      chunk_pos_ = body + len;
      if (op != static_cast<uint8_t>(Opcode::kMessage)) {
        handle(op, chunk_.substr(body, len), chunk_at_);
        continue;
      }
      if (!message(p + body, len, chunk_at_, "a Message in the Chunk", m)) continue;
    } else {
      if (done_) return false;
      uint8_t op = 0;
      uint64_t at = 0;
      if (!readRecord(&op, &record_, &at)) {
        done_ = true;
        return false;
      }
      if (op == static_cast<uint8_t>(Opcode::kChunk)) {
        openChunk(record_, at);
        continue;
      }
      if (op == static_cast<uint8_t>(Opcode::kDataEnd)) {
        counts_.data_end = true;
        finish();
        done_ = true;
        return false;
      }
      if (op == static_cast<uint8_t>(Opcode::kFooter)) {  // no Data End: an older writer
        counts_.footer = true;
        done_ = true;
        return false;
      }
      if (op != static_cast<uint8_t>(Opcode::kMessage)) {
        handle(op, record_, at);
        continue;
      }
      if (!message(reinterpret_cast<const uint8_t*>(record_.data()), record_.size(), at,
                   "a Message", m))
        continue;
    }
    if (!channels_.count(m->channel_id)) {
      if (!unknown_channels_[m->channel_id])
        issue(m->offset, "a Message at byte " + std::to_string(m->offset) + " names channel " +
                             std::to_string(m->channel_id) +
                             ", which no Channel record before it defines: its messages are "
                             "skipped");
      unknown_channels_[m->channel_id] = true;
      continue;
    }
    ++counts_.messages;
    return true;
  }
}

void Reader::finish() {
  // The summary repeats schemas and channels; its indexes and statistics are only counted.
  uint8_t op = 0;
  uint64_t at = 0;
  while (readRecord(&op, &record_, &at)) {
    if (op == static_cast<uint8_t>(Opcode::kFooter)) {
      counts_.footer = true;
      char magic[sizeof kMagic];
      if (size_ - pos_ < sizeof kMagic || std::fread(magic, 1, sizeof magic, f_) != sizeof magic ||
          std::memcmp(magic, kMagic, sizeof kMagic) != 0)
        issue(pos_, "the footer is not followed by the MCAP magic: the file is cut short");
      return;
    }
    counts_.summary = true;
    handle(op, record_, at);
  }
}

}  // namespace fusion::mcap
