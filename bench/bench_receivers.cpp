// Receiver decoding throughput (a harness that prints figures; never a timed test): the walk's
// u-blox log (RXM-RAWX, RXM-SFRBX, NAV-PVT and NMEA between them) through core/gnss's
// receiver stream as the gnss driver reads it (the decoder, the LNAV parity check and assembler,
// the observation builder), in 64 KiB reads, against Debian RTKLIB's `convbin` on the same file
// (which also writes RINEX: its figure is the whole conversion), side by side in one run.
//
//   bench_receivers [--repeat N] [FILE]     (default: 50 passes over the walk's log)
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <iterator>
#include <string>
#include <vector>

#include "fusion/gnss/receiver_stream.hpp"

namespace fg = fusion::gnss;

int main(int argc, char** argv) {
  int repeat = 50;
  std::string file =
      std::string(FUSION_SOURCE_DIR) + "/tests/data/gnss_imu_walk_rtklibexplorer/gnss_1730.ubx";
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "--repeat" && i + 1 < argc)
      repeat = std::atoi(argv[++i]);
    else
      file = a;
  }
  std::ifstream f(file, std::ios::binary);
  const std::vector<uint8_t> bytes((std::istreambuf_iterator<char>(f)), {});
  if (bytes.empty()) {
    std::fprintf(stderr, "cannot read %s\n", file.c_str());
    return 2;
  }
  std::size_t epochs = 0, ephemerides = 0;
  const auto t0 = std::chrono::steady_clock::now();
  for (int r = 0; r < repeat; ++r) {
    fg::ReceiverStream rs(fg::ReceiverProtocol::kUbx, 0);
    std::vector<fg::ReceiverEvent> ev;
    for (std::size_t i = 0; i < bytes.size(); i += 65536) {
      ev.clear();
      rs.feed(bytes.data() + i, std::min<std::size_t>(65536, bytes.size() - i), &ev);
      for (const auto& e : ev) {
        epochs += e.kind == fg::ReceiverEvent::Kind::kEpoch;
        ephemerides += e.kind == fg::ReceiverEvent::Kind::kEphemeris;
      }
    }
  }
  const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  const double mb = static_cast<double>(bytes.size()) * repeat / 1e6;
  std::printf("%s: %.2f MB, %d passes\n", file.c_str(), bytes.size() / 1e6, repeat);
  std::printf("core/gnss ubx: %.3f s, %.1f MB/s (%zu epochs, %zu ephemerides per pass)\n", s,
              mb / s, epochs / repeat, ephemerides / repeat);
  const int conv = std::max(1, repeat / 10);
  const std::string cmd =
      "convbin -r ubx -od -os -o /tmp/bench_receivers.obs -n "
      "/tmp/bench_receivers.nav " +
      file + " >/dev/null 2>&1";
  const auto c0 = std::chrono::steady_clock::now();
  for (int r = 0; r < conv; ++r)
    if (std::system(cmd.c_str()) != 0) {
      std::printf("convbin: not run (Debian package rtklib)\n");
      return 0;
    }
  const double cs = std::chrono::duration<double>(std::chrono::steady_clock::now() - c0).count();
  std::printf("RTKLIB convbin (decode + RINEX): %.3f s for %d passes, %.1f MB/s\n", cs, conv,
              static_cast<double>(bytes.size()) * conv / 1e6 / cs);
  return 0;
}
