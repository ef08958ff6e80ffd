// libFuzzer harness: the MCAP reader on any bytes, as `fusion mcap info` and the drivers'
// `source: mcap` read a file from anywhere. Every message is iterated and its bytes touched; a
// crash, a sanitizer report, an uncaught exception other than "not an MCAP file", a hang or an
// allocation beyond the reader's limit is a finding. The reader's record limit is lowered to
// 1 MiB so that a length field that lies cannot make the fuzzer allocate the default 512 MiB.
#include <cstddef>
#include <cstdint>
#include <stdexcept>

#include "fusion/mcap/reader.hpp"
#include "fusion/mcap/summary.hpp"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, std::size_t size) {
  fusion::mcap::ReaderOptions o;
  o.max_record_bytes = std::size_t{1} << 20;
  try {
    fusion::mcap::Reader r(data, size, "fuzz.mcap", o);
    fusion::mcap::MessageView m;
    uint64_t sum = 0;
    while (r.next(&m)) {
      for (std::size_t i = 0; i < m.size; ++i)
        sum += m.data[i];
      if (const auto it = r.channels().find(m.channel_id); it != r.channels().end())
        sum += it->second.topic.size() + (r.schemaOf(it->second) ? 1 : 0);
    }
    for (const auto& i : r.issues())
      sum += i.what.size();
    static volatile uint64_t sink;
    sink = sum;
  } catch (const std::runtime_error&) {  // not an MCAP file (bad magic): refused, not a crash
  }
  return 0;
}
