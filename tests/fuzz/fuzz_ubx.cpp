// libFuzzer harness: the u-blox decoder on any bytes, as a serial port or a log file delivers
// them, in chunks whose sizes the input's first byte chooses; every decoded subframe through the
// GPS LNAV parity check and assembler, every raw epoch through the observation builder. A
// crash, a sanitizer report, an exception, a hang or an allocation past the limits is a finding.
#include <cstddef>
#include <cstdint>
#include <vector>

#include "fusion/gnss/gps_lnav.hpp"
#include "fusion/gnss/ubx.hpp"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, std::size_t size) {
  if (size == 0) return 0;
  const std::size_t chunk = 1 + data[0] % 97;
  fusion::gnss::ubx::Decoder d(8192);
  fusion::gnss::ubx::ObservationBuilder obs;
  fusion::gnss::LnavAssembler lnav;
  std::vector<fusion::gnss::ubx::Message> out;
  int week = 0;
  uint64_t sum = 0;
  for (std::size_t i = 1; i < size; i += chunk) {
    out.clear();
    d.feed(data + i, std::min(chunk, size - i), &out);
    for (const auto& m : out) {
      if (const auto* e = std::get_if<fusion::gnss::ubx::RawEpoch>(&m)) {
        week = e->time.week;
        sum += obs.epoch(*e).sats.size();
      } else if (const auto* s = std::get_if<fusion::gnss::ubx::NavSubframe>(&m)) {
        if (s->words.size() != 10) continue;
        std::array<uint32_t, 10> w;
        std::copy(s->words.begin(), s->words.end(), w.begin());
        fusion::gnss::LnavSubframe sf;
        if (s->words_have_parity) {
          if (!fusion::gnss::checkLnavParity(w, &sf, nullptr)) continue;
        } else {
          std::copy(w.begin(), w.end(), sf.begin());
        }
        if (const auto e = lnav.add(s->sv_id, sf, week)) sum += static_cast<uint64_t>(e->prn);
      }
    }
  }
  static volatile uint64_t sink;
  sink = sum;
  return 0;
}
