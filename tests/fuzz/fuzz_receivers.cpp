// libFuzzer harness: the receiver decoders of core/gnss on any bytes, as a serial port or a log
// file delivers them. The first byte picks the decoder (mod 3: u-blox UBX, RTCM 3, NMEA 0183)
// and the chunk size (1..97); UBX's GPS subframes then go through the LNAV parity check and
// assembler and its raw epochs through the observation builder. A crash, a sanitizer report, an
// exception, a hang or an allocation past the limits is a finding.
#include <cstddef>
#include <cstdint>
#include <vector>

#include "fusion/gnss/gps_lnav.hpp"
#include "fusion/gnss/nmea.hpp"
#include "fusion/gnss/rtcm3.hpp"
#include "fusion/gnss/ubx.hpp"

namespace fg = fusion::gnss;

namespace {
uint64_t ubx(const uint8_t* data, std::size_t size, std::size_t chunk) {
  fg::ubx::Decoder d(8192);
  fg::ubx::ObservationBuilder obs;
  fg::LnavAssembler lnav;
  std::vector<fg::ubx::Message> out;
  int week = 0;
  uint64_t sum = 0;
  for (std::size_t i = 0; i < size; i += chunk) {
    out.clear();
    d.feed(data + i, std::min(chunk, size - i), &out);
    for (const auto& m : out) {
      if (const auto* e = std::get_if<fg::ubx::RawEpoch>(&m)) {
        week = e->time.week;
        sum += obs.epoch(*e).sats.size();
      } else if (const auto* s = std::get_if<fg::ubx::NavSubframe>(&m)) {
        if (s->words.size() != 10) continue;
        std::array<uint32_t, 10> w;
        std::copy(s->words.begin(), s->words.end(), w.begin());
        fg::LnavSubframe sf;
        if (s->words_have_parity) {
          if (!fg::checkLnavParity(w, &sf, nullptr)) continue;
        } else {
          std::copy(w.begin(), w.end(), sf.begin());
        }
        if (const auto e = lnav.add(s->sv_id, sf, week)) sum += static_cast<uint64_t>(e->prn);
      }
    }
  }
  return sum;
}
uint64_t rtcm(const uint8_t* data, std::size_t size, std::size_t chunk) {
  fg::rtcm3::Decoder d(2381);
  std::vector<fg::rtcm3::Message> out;
  uint64_t sum = 0;
  for (std::size_t i = 0; i < size; i += chunk) {
    out.clear();
    d.feed(data + i, std::min(chunk, size - i), &out);
    for (const auto& m : out)
      if (const auto* x = std::get_if<fg::rtcm3::Msm>(&m)) sum += x->signals.size();
  }
  return sum;
}
uint64_t nmea(const uint8_t* data, std::size_t size, std::size_t chunk) {
  fg::nmea::Decoder d;
  std::vector<fg::nmea::Sentence> out;
  for (std::size_t i = 0; i < size; i += chunk)
    d.feed(data + i, std::min(chunk, size - i), &out);
  return out.size();
}
}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, std::size_t size) {
  if (size == 0) return 0;
  const std::size_t chunk = 1 + (data[0] / 3) % 97;
  static volatile uint64_t sink;
  switch (data[0] % 3) {
    case 0:
      sink = ubx(data + 1, size - 1, chunk);
      break;
    case 1:
      sink = rtcm(data + 1, size - 1, chunk);
      break;
    default:
      sink = nmea(data + 1, size - 1, chunk);
      break;
  }
  return 0;
}
