#pragma once
// One line of a text file, read without ever holding more than a bound of it: a file with a
// 1 GB line (corrupt, or /dev/zero-like content) costs the bound, not a gigabyte, and is refused
// with its location by the caller.
#include <cstddef>
#include <istream>
#include <string>

namespace fusion::sensorlog {

/// Reads up to the next '\n' (dropped) into `line`. A line longer than max_chars keeps its first
/// max_chars characters, the rest is skipped, and *length says how long it was. False at the end
/// of the stream with nothing read.
inline bool boundedGetline(std::istream& in, std::string& line, std::size_t max_chars,
                           std::size_t* length) {
  line.clear();
  std::size_t n = 0;
  bool any = false;
  std::streambuf* sb = in.rdbuf();
  for (;;) {
    const int c = sb->sbumpc();
    if (c == std::char_traits<char>::eof()) {
      if (!any) in.setstate(std::ios::eofbit | std::ios::failbit);
      break;
    }
    any = true;
    if (c == '\n') break;
    if (n < max_chars) line.push_back(static_cast<char>(c));
    ++n;
  }
  if (length) *length = n;
  return any;
}

}  // namespace fusion::sensorlog
