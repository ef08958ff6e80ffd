// fusion::mcap: what the writer writes the reader reads back (every compression), and a damaged
// file loses only what is damaged, with each loss named by its byte offset: a file cut anywhere,
// a chunk with a bad CRC, an unknown compression, a record length past the end of the file.
// (Interoperability is tested against @mcap/core in tests/mcap_interop.)
#include <gtest/gtest.h>

#include <fstream>
#include <string>
#include <vector>

#include "fusion/mcap/reader.hpp"
#include "fusion/mcap/writer.hpp"

namespace mc = fusion::mcap;

namespace {

std::string tmp(const std::string& name) {
  return "/tmp/fusion-test-mcap-" + std::to_string(getpid()) + "-" + name + ".mcap";
}

std::string slurp(const std::string& path) {
  std::ifstream f(path, std::ios::binary);
  return std::string(std::istreambuf_iterator<char>(f), {});
}

// Two channels, n messages each, in chunks of about `chunk` bytes; message i of channel c has
// log time 1e9 + 1e6 i + c, publish time one less, and the payload "c:i" repeated.
void writeFile(const std::string& path, mc::Compression c, int n, std::size_t chunk = 4096) {
  mc::WriterOptions o;
  o.compression = c;
  o.chunk_bytes = chunk;
  mc::Writer w(path, o);
  const uint16_t s = w.addSchema("pkg/msg/T", "ros2msg", "float64 x\n");
  const uint16_t a = w.addChannel(s, "/a", "cdr", {{"offered_qos_profiles", ""}});
  const uint16_t b = w.addChannel(s, "/b", "cdr");
  w.addMetadata({"run", {{"vehicle", "demo"}}});
  for (int i = 0; i < n; ++i)
    for (uint16_t ch : {a, b}) {
      std::string data;
      for (int k = 0; k < 8; ++k)
        data += std::to_string(ch) + ":" + std::to_string(i) + ";";
      const uint64_t t = 1'000'000'000ull + 1'000'000ull * static_cast<uint64_t>(i) + ch;
      w.write(ch, static_cast<uint32_t>(i), t, t - 1, data.data(), data.size());
    }
  w.addAttachment({5, 6, "launch.yaml", "application/yaml", "vehicle: demo\n"});
  w.close();
}

struct Read {
  std::vector<std::pair<uint16_t, uint32_t>> messages;  // channel, sequence
  std::vector<mc::ReadIssue> issues;
  mc::ReadCounts counts;
};

Read readAll(const std::string& path) {
  mc::Reader r(path);
  Read out;
  mc::MessageView m;
  while (r.next(&m)) {
    std::string want;
    for (int k = 0; k < 8; ++k)
      want += std::to_string(m.channel_id) + ":" + std::to_string(m.sequence) + ";";
    EXPECT_EQ(std::string(reinterpret_cast<const char*>(m.data), m.size), want);
    EXPECT_EQ(m.log_time, 1'000'000'000ull + 1'000'000ull * m.sequence + m.channel_id);
    EXPECT_EQ(m.publish_time + 1, m.log_time);
    out.messages.push_back({m.channel_id, m.sequence});
  }
  out.issues = r.issues();
  out.counts = r.counts();
  return out;
}

std::string issuesOf(const Read& r) {
  std::string s;
  for (const auto& i : r.issues)
    s += std::to_string(i.offset) + ": " + i.what + "\n";
  return s;
}

}  // namespace

TEST(Mcap, WhatTheWriterWritesReadsBackWithEveryCompression) {
  for (auto c : {mc::Compression::kNone, mc::Compression::kLz4, mc::Compression::kZstd}) {
    const std::string path = tmp(std::string("round-") + mc::toString(c));
    writeFile(path, c, 500);
    const Read r = readAll(path);
    ASSERT_EQ(r.messages.size(), 1000u) << mc::toString(c);
    EXPECT_TRUE(r.issues.empty()) << issuesOf(r);
    EXPECT_GT(r.counts.chunks, 5u);
    EXPECT_EQ(r.counts.chunks_skipped, 0u);
    EXPECT_EQ(r.counts.chunks_by_compression.at(mc::toString(c)), r.counts.chunks);
    EXPECT_EQ(r.counts.message_indexes, 2 * r.counts.chunks);  // one per channel per chunk
    EXPECT_TRUE(r.counts.data_end && r.counts.summary && r.counts.statistics && r.counts.footer);
    EXPECT_EQ(r.counts.chunk_indexes, r.counts.chunks);
    mc::Reader again(path);
    mc::MessageView m;
    while (again.next(&m)) {
    }
    EXPECT_EQ(again.profile(), "ros2");
    ASSERT_EQ(again.channels().size(), 2u);
    EXPECT_EQ(again.channels().at(0).topic, "/a");
    EXPECT_EQ(again.channels().at(0).metadata.count("offered_qos_profiles"), 1u);
    EXPECT_EQ(again.schemaOf(again.channels().at(1))->name, "pkg/msg/T");
    ASSERT_EQ(again.attachments().size(), 1u);
    EXPECT_EQ(again.attachments()[0].data, "vehicle: demo\n");
    ASSERT_EQ(again.metadata().size(), 1u);
    EXPECT_EQ(again.metadata()[0].values.at("vehicle"), "demo");
    std::remove(path.c_str());
  }
}

TEST(Mcap, AFileCutAnywhereReadsUpToTheCutAndSaysWhere) {
  const std::string path = tmp("whole");
  writeFile(path, mc::Compression::kZstd, 400, 2048);
  const std::string bytes = slurp(path);
  std::size_t last = 0;
  for (std::size_t cut = 8; cut < bytes.size(); cut += bytes.size() / 97 + 1) {
    const std::string p = tmp("cut");
    std::ofstream(p, std::ios::binary).write(bytes.data(), static_cast<std::streamsize>(cut));
    const Read r = readAll(p);
    // Every message of every chunk before the cut, in order, and nothing invented.
    EXPECT_GE(r.messages.size(), last) << cut;
    last = r.messages.size();
    for (std::size_t i = 0; i < r.messages.size(); ++i)
      EXPECT_EQ(r.messages[i].second, i / 2);
    if (!r.counts.data_end) {
      ASSERT_FALSE(r.issues.empty()) << cut;
      EXPECT_NE(r.issues.back().what.find("cut short"), std::string::npos) << issuesOf(r);
    }
    std::remove(p.c_str());
  }
  EXPECT_EQ(last, 800u);
  std::remove(path.c_str());
}

TEST(Mcap, AChunkWithABadCrcIsSkippedCountedAndNamedTheRestIsRead) {
  const std::string path = tmp("crc");
  writeFile(path, mc::Compression::kNone, 300, 2048);
  std::string bytes = slurp(path);
  // The first message of the second chunk: its payload "0:N;" lies inside the chunk's records.
  const std::size_t second = bytes.find(std::string("\x06", 1), bytes.find("0:0;") + 1);
  ASSERT_NE(second, std::string::npos);
  const std::size_t payload = bytes.find(";", second + 100);
  bytes[payload] = '!';
  const std::string p = tmp("crc-bad");
  std::ofstream(p, std::ios::binary)
      .write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
  const Read whole = readAll(path), r = readAll(p);
  EXPECT_EQ(r.counts.chunks_skipped, 1u);
  EXPECT_EQ(r.counts.chunks, whole.counts.chunks);
  EXPECT_LT(r.messages.size(), whole.messages.size());
  EXPECT_GT(r.messages.size(), whole.messages.size() / 2);
  ASSERT_EQ(r.issues.size(), 1u) << issuesOf(r);
  EXPECT_NE(r.issues[0].what.find("CRC mismatch"), std::string::npos) << issuesOf(r);
  EXPECT_NE(r.issues[0].what.find("Chunk at byte " + std::to_string(r.issues[0].offset)),
            std::string::npos);
  std::remove(path.c_str());
  std::remove(p.c_str());
}

TEST(Mcap, AnUnknownCompressionAndALengthPastTheEndAreNamed) {
  const std::string path = tmp("brotli");
  writeFile(path, mc::Compression::kLz4, 200, 2048);
  std::string bytes = slurp(path);
  const std::size_t lz4 = bytes.find("lz4");
  ASSERT_NE(lz4, std::string::npos);
  bytes.replace(lz4, 3, "xz9");
  const std::string p = tmp("brotli-bad");
  std::ofstream(p, std::ios::binary)
      .write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
  const Read r = readAll(p);
  ASSERT_FALSE(r.issues.empty());
  EXPECT_NE(r.issues[0].what.find("unknown compression 'xz9'"), std::string::npos) << issuesOf(r);
  EXPECT_EQ(r.counts.chunks_skipped, 1u);
  EXPECT_GT(r.messages.size(), 0u);
  // A record whose length runs past the end: the file is cut there.
  std::string big = slurp(path);
  const std::size_t chunk = big.find(std::string("\x06", 1), 30);
  for (int k = 1; k <= 8; ++k)
    big[chunk + static_cast<std::size_t>(k)] = k == 8 ? '\x10' : '\0';
  const std::string q = tmp("past");
  std::ofstream(q, std::ios::binary).write(big.data(), static_cast<std::streamsize>(big.size()));
  const Read s = readAll(q);
  ASSERT_FALSE(s.issues.empty());
  EXPECT_NE(s.issues.back().what.find("past the end of the file"), std::string::npos)
      << issuesOf(s);
  std::remove(path.c_str());
  std::remove(p.c_str());
  std::remove(q.c_str());
}

TEST(Mcap, NotAnMcapIsRefusedWithItsPath) {
  const std::string p = tmp("csv");
  std::ofstream(p) << "t_ns,x\n1,2\n";
  try {
    mc::Reader r(p);
    FAIL() << "a CSV file was read as MCAP";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find(p + ": not an MCAP file"), std::string::npos);
  }
  std::remove(p.c_str());
}
