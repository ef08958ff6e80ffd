#pragma once
// CRC-32 (IEEE 802.3, reflected polynomial 0xEDB88320: zlib's), as MCAP's CRC fields use it.
#include <cstddef>
#include <cstdint>

namespace fusion::mcap {

/// Continues a CRC over `n` more bytes: crc32(crc32(0, a), b) == crc32 of a then b.
uint32_t crc32(uint32_t crc, const void* data, std::size_t n);

}  // namespace fusion::mcap
