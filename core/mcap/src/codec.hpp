#pragma once
// Chunk compression and decompression (zstd; lz4 in the LZ4 frame format MCAP uses).
#include <cstdint>
#include <string>

#include "fusion/mcap/records.hpp"

namespace fusion::mcap {

/// Appends the compressed `in` to `out`.
void compress(Compression c, const std::string& in, std::string* out, int zstd_level);
/// Decompresses `in` into `out`, which must come to exactly `size` bytes; an empty string on
/// success, else what went wrong (the data is corrupt, or not `size` bytes).
std::string decompress(Compression c, const uint8_t* in, std::size_t n, std::size_t size,
                       std::string* out);

}  // namespace fusion::mcap
