// libFuzzer harness: the receiver decoders of core/gnss on any bytes, as a serial port or a log
// file delivers them, through receiver_stream.hpp as the gnss driver reads them. The first byte
// picks the protocol (mod 3: u-blox UBX, RTCM 3, NMEA 0183) and the chunk size (1..97): the
// decoders, the GPS LNAV parity check and assembler, the observation builder, the RTCM and NMEA
// epoch assembly all run. A crash, a sanitizer report, an exception, a hang or an allocation
// past the limits is a finding.
#include <cstddef>
#include <cstdint>
#include <vector>

#include "fusion/gnss/receiver_stream.hpp"

namespace fg = fusion::gnss;

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, std::size_t size) {
  if (size == 0) return 0;
  const std::size_t chunk = 1 + (data[0] / 3) % 97;
  const fg::ReceiverProtocol protocol = data[0] % 3 == 0   ? fg::ReceiverProtocol::kUbx
                                        : data[0] % 3 == 1 ? fg::ReceiverProtocol::kRtcm3
                                                           : fg::ReceiverProtocol::kNmea;
  fg::ReceiverStream rs(protocol, 2381);
  std::vector<fg::ReceiverEvent> ev;
  for (std::size_t i = 1; i < size; i += chunk) {
    ev.clear();
    rs.feed(data + i, std::min(chunk, size - i), &ev);
  }
  rs.finish(&ev);
  static volatile std::size_t sink;
  sink = ev.size() + rs.counts().size();
  return 0;
}
