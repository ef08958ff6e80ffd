// core/gnss's u-blox decoder and the GPS LNAV assembler on streams as real links deliver them:
// any chunking, bad checksums, truncated frames, a length past the buffer, a subframe with bad
// parity, a week-number rollover, 10 MB of random bytes between messages. Each refusal is
// counted by reason and the next good message is decoded. (Equality with RTKLIB on real logs:
// tests/integration/test_receiver_rtklib.cpp.)
#include <gtest/gtest.h>

#include <cstring>
#include <fstream>
#include <iterator>
#include <random>

#include "fusion/gnss/gps_lnav.hpp"
#include "fusion/gnss/ubx.hpp"

using namespace fusion::gnss;

namespace {

std::vector<uint8_t> frame(uint8_t cls, uint8_t id, const std::vector<uint8_t>& payload) {
  const std::size_t n = payload.size();
  std::vector<uint8_t> f(n + 8, 0);
  f[0] = 0xB5;
  f[1] = 0x62;
  f[2] = cls;
  f[3] = id;
  f[4] = static_cast<uint8_t>(n & 0xFF);
  f[5] = static_cast<uint8_t>(n >> 8);
  for (std::size_t k = 0; k < n; ++k)
    f[6 + k] = payload[k];
  uint8_t a = 0, b = 0;
  for (std::size_t k = 2; k < 6 + n; ++k) {
    a = static_cast<uint8_t>(a + f[k]);
    b = static_cast<uint8_t>(b + a);
  }
  f[6 + n] = a;
  f[7 + n] = b;
  return f;
}
void put4(std::vector<uint8_t>& p, std::size_t at, uint32_t v) {
  for (int i = 0; i < 4; ++i)
    p[at + static_cast<std::size_t>(i)] = static_cast<uint8_t>(v >> (8 * i));
}
std::vector<uint8_t> navPvt(uint32_t itow_ms, int32_t lat_e7) {
  std::vector<uint8_t> p(92, 0);
  put4(p, 0, itow_ms);
  p[20] = 3;            // 3D
  p[21] = 0x01 | 0x80;  // fix ok, carrier fixed
  put4(p, 28, static_cast<uint32_t>(lat_e7));
  put4(p, 40, 14);  // hAcc 14 mm
  return frame(0x01, 0x07, p);
}
std::vector<uint8_t> readFile(const std::string& path) {
  std::ifstream f(path, std::ios::binary);
  return std::vector<uint8_t>((std::istreambuf_iterator<char>(f)), {});
}
std::vector<ubx::Message> decodeAll(ubx::Decoder& d, const std::vector<uint8_t>& bytes,
                                    std::size_t chunk) {
  std::vector<ubx::Message> out;
  for (std::size_t i = 0; i < bytes.size(); i += chunk)
    d.feed(bytes.data() + i, std::min(chunk, bytes.size() - i), &out);
  return out;
}

}  // namespace

TEST(Ubx, NavPvtFieldsAndAnyChunking) {
  const auto f = navPvt(123456, 400967000);
  for (std::size_t chunk : {std::size_t{1}, std::size_t{7}, f.size()}) {
    ubx::Decoder d;
    const auto out = decodeAll(d, f, chunk);
    ASSERT_EQ(out.size(), 1u) << chunk;
    const auto& v = std::get<ubx::NavPvt>(out[0]);
    EXPECT_EQ(v.itow_ms, 123456u);
    EXPECT_DOUBLE_EQ(v.lat_deg, 40.0967);
    EXPECT_DOUBLE_EQ(v.h_acc_m, 0.014);
    EXPECT_TRUE(v.fixOk());
    EXPECT_EQ(v.carrierSolution(), 2);
    EXPECT_EQ(d.counts().count("garbage_bytes"), 0u);
  }
}

TEST(Ubx, BadFramesAreSkippedByReasonAndTheNextGoodOneDecoded) {
  std::vector<uint8_t> s;
  auto add = [&](const std::vector<uint8_t>& x) { s.insert(s.end(), x.begin(), x.end()); };
  add(navPvt(1000, 1));
  auto bad = navPvt(2000, 2);
  bad[20] ^= 0xFF;  // a flipped byte: checksum
  add(bad);
  add(navPvt(3000, 3));
  auto cut = navPvt(4000, 4);
  cut.resize(50);  // truncated: its claimed length swallows the start of the next frame
  add(cut);
  add(navPvt(5000, 5));
  // A length field past any buffer (60 000 bytes claimed) followed by a good frame.
  add({0xB5, 0x62, 0x02, 0x15, 0x60, 0xEA});
  add(navPvt(6000, 6));
  // A payload shorter than its message needs.
  add(frame(0x01, 0x07, std::vector<uint8_t>(40, 0)));
  add(navPvt(7000, 7));
  ubx::Decoder d(16384);
  const auto out = decodeAll(d, s, 5);
  std::vector<uint32_t> got;
  for (const auto& m : out)
    got.push_back(std::get<ubx::NavPvt>(m).itow_ms);
  // The truncated frame's checksum fails over its claimed length; 5000 is found again after it.
  EXPECT_EQ(got, (std::vector<uint32_t>{1000, 3000, 5000, 6000, 7000}));
  EXPECT_EQ(d.counts().at("checksum"), 2u);
  EXPECT_EQ(d.counts().at("too_long"), 1u);
  EXPECT_EQ(d.counts().at("short_payload"), 1u);
  EXPECT_GT(d.counts().at("garbage_bytes"), 0u);
}

TEST(Ubx, TenMegabytesOfRandomBytesBetweenMessages) {
  std::mt19937 rng(7);
  std::vector<uint8_t> s = navPvt(1, 1);
  std::vector<uint8_t> noise(10u << 20);
  for (auto& b : noise)
    b = static_cast<uint8_t>(rng());
  s.insert(s.end(), noise.begin(), noise.end());
  const auto last = navPvt(2, 2);
  s.insert(s.end(), last.begin(), last.end());
  ubx::Decoder d;
  const auto out = decodeAll(d, s, 65536);
  // Random bytes can hold a frame whose checksum passes by chance (1 in 65 536 sync pairs with
  // a fitting length): what matters is that both real messages come out, in order.
  ASSERT_GE(out.size(), 2u);
  EXPECT_EQ(std::get<ubx::NavPvt>(out.front()).itow_ms, 1u);
  ASSERT_TRUE(std::holds_alternative<ubx::NavPvt>(out.back()));
  EXPECT_EQ(std::get<ubx::NavPvt>(out.back()).itow_ms, 2u);
  EXPECT_GT(d.counts().at("garbage_bytes"), 9u << 20);
}

// The walk's GPS L1 C/A subframes pass their parity; one bit flipped fails at its word.
TEST(GpsLnav, ParityOfRealSubframesAndABitFlipped) {
  const auto bytes =
      readFile(std::string(FUSION_TEST_DATA_DIR) + "/gnss_imu_walk_rtklibexplorer/gnss_1730.ubx");
  ASSERT_FALSE(bytes.empty());
  ubx::Decoder d;
  const auto out = decodeAll(d, bytes, 4096);
  int passed = 0, tried = 0;
  std::array<uint32_t, 10> first{};
  for (const auto& m : out) {
    const auto* s = std::get_if<ubx::NavSubframe>(&m);
    if (!s || s->gnss_id != 0 || s->sig_id != 0 || s->words.size() != 10) continue;
    std::array<uint32_t, 10> w;
    std::copy(s->words.begin(), s->words.end(), w.begin());
    if (tried == 0) first = w;
    LnavSubframe sf;
    ++tried;
    passed += checkLnavParity(w, &sf, nullptr);
  }
  EXPECT_EQ(tried, 80);
  EXPECT_EQ(passed, 80);
  first[4] ^= 1u << 12;  // a data bit of word 5
  LnavSubframe sf;
  int bad = 0;
  EXPECT_FALSE(checkLnavParity(first, &sf, &bad));
  EXPECT_EQ(bad, 5);
}

// Subframe 1's week is 10 bits: resolved against the receiver's week, across a rollover.
TEST(GpsLnav, TheTenBitWeekIsResolvedAcrossARollover) {
  const auto bytes =
      readFile(std::string(FUSION_TEST_DATA_DIR) + "/gnss_imu_walk_rtklibexplorer/gnss_1730.ubx");
  ubx::Decoder d;
  const auto out = decodeAll(d, bytes, 4096);
  for (const int receiver_week : {2381, 2381 + 3, 2381 - 3}) {
    LnavAssembler a;
    int n = 0;
    for (const auto& m : out) {
      const auto* s = std::get_if<ubx::NavSubframe>(&m);
      if (!s || s->gnss_id != 0 || s->sig_id != 0) continue;
      std::array<uint32_t, 10> w;
      std::copy(s->words.begin(), s->words.end(), w.begin());
      LnavSubframe sf;
      if (!checkLnavParity(w, &sf, nullptr)) continue;
      if (const auto e = a.add(s->sv_id, sf, receiver_week)) {
        EXPECT_EQ(e->toe.week, 2381);  // 2381 = 2 * 1024 + 333
        ++n;
      }
    }
    EXPECT_EQ(n, 4) << receiver_week;
  }
  // The resolution itself, at and across rollovers (week 1024 and 2048 began one).
  EXPECT_EQ(resolveGpsWeek(333, 3405), 3405);
  EXPECT_EQ(resolveGpsWeek(1023, 2048), 2047);  // sent just before the rollover, read after it
  EXPECT_EQ(resolveGpsWeek(0, 2047), 2048);     // and the other way
  EXPECT_EQ(resolveGpsWeek(333, 2381 + 500), 2381);
  EXPECT_EQ(resolveGpsWeek(333, 0), 2381);  // no receiver week: the current era (2048..3071)
}
