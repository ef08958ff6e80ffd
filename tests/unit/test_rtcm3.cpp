// core/gnss's RTCM 3 decoder on streams as links deliver them: the CRC-24Q, a station position
// (1005/1006) built here bit by bit, and RTKLIB's GMSD stream with a flipped byte, a cut frame,
// a frame start whose reserved bits are set and noise between frames: each refusal counted by
// reason, every other frame decoded. (Equality with RTKLIB: test_receiver_rtklib.)
#include <gtest/gtest.h>

#include <fstream>
#include <iterator>
#include <random>

#include "fusion/gnss/rtcm3.hpp"

using namespace fusion::gnss;

namespace {
struct Bits {
  std::vector<uint8_t> bytes;
  std::size_t n = 0;
  void put(uint64_t v, int len) {
    for (int i = len - 1; i >= 0; --i) {
      if (n % 8 == 0) bytes.push_back(0);
      if ((v >> i) & 1) bytes.back() |= static_cast<uint8_t>(0x80 >> (n % 8));
      ++n;
    }
  }
};
std::vector<uint8_t> frame(const std::vector<uint8_t>& payload) {
  const std::size_t n = payload.size();
  std::vector<uint8_t> f(n + 6, 0);
  f[0] = 0xD3;
  f[1] = static_cast<uint8_t>(n >> 8);
  f[2] = static_cast<uint8_t>(n & 0xFF);
  for (std::size_t k = 0; k < n; ++k)
    f[3 + k] = payload[k];
  const uint32_t crc = rtcm3::crc24q(f.data(), n + 3);
  f[3 + n] = static_cast<uint8_t>(crc >> 16);
  f[4 + n] = static_cast<uint8_t>(crc >> 8);
  f[5 + n] = static_cast<uint8_t>(crc);
  return f;
}
std::vector<uint8_t> station1006(double x, double y, double z, double h) {
  Bits b;
  b.put(1006, 12);
  b.put(42, 12);
  b.put(0, 6);
  b.put(7, 4);  // GPS, GLONASS, Galileo, reference station
  b.put(static_cast<uint64_t>(std::llround(x * 1e4)) & ((uint64_t{1} << 38) - 1), 38);
  b.put(0, 2);
  b.put(static_cast<uint64_t>(std::llround(y * 1e4)) & ((uint64_t{1} << 38) - 1), 38);
  b.put(0, 2);
  b.put(static_cast<uint64_t>(std::llround(z * 1e4)) & ((uint64_t{1} << 38) - 1), 38);
  b.put(static_cast<uint64_t>(std::llround(h * 1e4)), 16);
  return frame(b.bytes);
}
}  // namespace

TEST(Rtcm3, Crc24qOfAKnownFrame) {
  // The check value of CRC-24Q (OpenPGP's polynomial 0x864CFB, initial 0) on "123456789".
  const std::string s = "123456789";
  EXPECT_EQ(rtcm3::crc24q(reinterpret_cast<const uint8_t*>(s.data()), s.size()), 0xCDE703u);
}

TEST(Rtcm3, StationPositionAndBadFramesAmongRealOnes) {
  std::ifstream f(std::string(FUSION_TEST_DATA_DIR) + "/rtklib_rcvraw/GMSD7_20121014.rtcm3",
                  std::ios::binary);
  const std::vector<uint8_t> real((std::istreambuf_iterator<char>(f)), {});
  rtcm3::Decoder ref(1710);
  std::vector<rtcm3::Message> all;
  ref.feed(real.data(), real.size(), &all);
  const std::size_t good = all.size();
  ASSERT_GT(good, 1000u);

  std::vector<uint8_t> s = station1006(-3947762.7496, 3364399.8789, 3699428.5111, 1.234);
  std::mt19937 rng(3);
  for (int i = 0; i < 5000; ++i)
    s.push_back(static_cast<uint8_t>(rng()));
  for (const uint8_t x : real)
    s.push_back(x);
  auto bad = station1006(1, 2, 3, 0);
  bad[10] ^= 0x01;  // CRC fails
  s.insert(s.end(), bad.begin(), bad.end());
  for (const uint8_t x : {0xD3, 0xFF, 0x10})  // reserved bits set: not a frame
    s.push_back(x);
  auto cut = station1006(1, 2, 3, 0);
  cut.resize(12);  // cut: its length swallows the next frame, whose CRC then fails the cut one
  s.insert(s.end(), cut.begin(), cut.end());
  const auto last = station1006(4, 5, 6, 0.5);
  s.insert(s.end(), last.begin(), last.end());

  for (std::size_t chunk : {std::size_t{1}, std::size_t{333}, s.size()}) {
    rtcm3::Decoder d(1710);
    std::vector<rtcm3::Message> out;
    for (std::size_t i = 0; i < s.size(); i += chunk)
      d.feed(s.data() + i, std::min(chunk, s.size() - i), &out);
    // The random bytes may hold a frame by chance (1 in 2^24 CRCs): at least every real one.
    ASSERT_GE(out.size(), good + 2) << chunk;
    const auto& first = std::get<rtcm3::StationPosition>(out.front());
    EXPECT_EQ(first.message, 1006);
    EXPECT_EQ(first.station, 42);
    EXPECT_NEAR(first.ecef_m[0], -3947762.7496, 1e-9);
    EXPECT_NEAR(first.ecef_m[1], 3364399.8789, 1e-9);
    EXPECT_NEAR(first.ecef_m[2], 3699428.5111, 1e-9);
    EXPECT_NEAR(first.antenna_height_m, 1.234, 1e-9);
    const auto& end = std::get<rtcm3::StationPosition>(out.back());
    EXPECT_NEAR(end.ecef_m[2], 6, 1e-9);
    EXPECT_GE(d.counts().at("crc"), 2u);
    EXPECT_GE(d.counts().at("reserved_bits"), 1u);
    EXPECT_GT(d.counts().at("garbage_bytes"), 4000u);
  }
}
