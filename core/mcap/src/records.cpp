#include "fusion/mcap/records.hpp"

#include <cstdio>

namespace fusion::mcap {

std::string opcodeName(uint8_t op) {
  static const char* names[] = {"",           "Header",           "Footer",
                                "Schema",     "Channel",          "Message",
                                "Chunk",      "Message Index",    "Chunk Index",
                                "Attachment", "Attachment Index", "Statistics",
                                "Metadata",   "Metadata Index",   "Summary Offset",
                                "Data End"};
  if (op >= 1 && op <= 0x0F) return names[op];
  char buf[24];
  std::snprintf(buf, sizeof buf, "opcode 0x%02x", op);
  return buf;
}

const char* toString(Compression c) {
  switch (c) {
    case Compression::kLz4:
      return "lz4";
    case Compression::kZstd:
      return "zstd";
    case Compression::kNone:
      break;
  }
  return "";
}

bool parseCompression(const std::string& name, Compression* c) {
  if (name.empty() || name == "none") {
    *c = Compression::kNone;
  } else if (name == "lz4") {
    *c = Compression::kLz4;
  } else if (name == "zstd") {
    *c = Compression::kZstd;
  } else {
    return false;
  }
  return true;
}

}  // namespace fusion::mcap
