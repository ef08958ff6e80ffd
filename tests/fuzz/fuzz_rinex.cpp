// libFuzzer harness: the RINEX observation and navigation parsers (the gnss driver's `rinex`
// source). Any input must end in a RinexError or a parsed file; anything else is a finding.
#include <cstddef>
#include <cstdint>
#include <string>

#include "fusion/gnss/rinex.hpp"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  try {
    (void)fusion::gnss::parseRinexObs(text, "fuzz.obs");
  } catch (const fusion::gnss::RinexError&) {
  }
  try {
    (void)fusion::gnss::parseRinexNav(text, "fuzz.nav");
  } catch (const fusion::gnss::RinexError&) {
  }
  return 0;
}
