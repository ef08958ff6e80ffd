#include "codec.hpp"

#include <lz4frame.h>
#include <zstd.h>

#include <stdexcept>

namespace fusion::mcap {

void compress(Compression c, const std::string& in, std::string* out, int zstd_level) {
  const std::size_t at = out->size();
  if (c == Compression::kNone) {
    out->append(in);
  } else if (c == Compression::kZstd) {
    out->resize(at + ZSTD_compressBound(in.size()));
    const std::size_t n =
        ZSTD_compress(&(*out)[at], out->size() - at, in.data(), in.size(), zstd_level);
    if (ZSTD_isError(n)) throw std::runtime_error(std::string("zstd: ") + ZSTD_getErrorName(n));
    out->resize(at + n);
  } else {
    LZ4F_preferences_t prefs{};
    prefs.frameInfo.contentSize = in.size();
    out->resize(at + LZ4F_compressFrameBound(in.size(), &prefs));
    const std::size_t n =
        LZ4F_compressFrame(&(*out)[at], out->size() - at, in.data(), in.size(), &prefs);
    if (LZ4F_isError(n)) throw std::runtime_error(std::string("lz4: ") + LZ4F_getErrorName(n));
    out->resize(at + n);
  }
}

std::string decompress(Compression c, const uint8_t* in, std::size_t n, std::size_t size,
                       std::string* out) {
  out->assign(size, '\0');
  if (c == Compression::kNone) {
    if (n != size)
      return "its records are " + std::to_string(n) + " bytes, not " + std::to_string(size);
    out->assign(reinterpret_cast<const char*>(in), n);
    return "";
  }
  if (c == Compression::kZstd) {
    const std::size_t got = ZSTD_decompress(out->data(), size, in, n);
    if (ZSTD_isError(got)) return std::string("zstd: ") + ZSTD_getErrorName(got);
    if (got != size)
      return "zstd gave " + std::to_string(got) + " bytes, not " + std::to_string(size);
    return "";
  }
  LZ4F_dctx* ctx = nullptr;
  if (LZ4F_isError(LZ4F_createDecompressionContext(&ctx, LZ4F_VERSION))) return "lz4: no context";
  std::size_t done_in = 0, done_out = 0;
  std::string error;
  for (;;) {
    std::size_t src = n - done_in, dst = size - done_out;
    const std::size_t r =
        LZ4F_decompress(ctx, out->data() + done_out, &dst, in + done_in, &src, nullptr);
    if (LZ4F_isError(r)) {
      error = std::string("lz4: ") + LZ4F_getErrorName(r);
      break;
    }
    done_in += src;
    done_out += dst;
    if (r == 0) break;  // the frame is complete
    if (src == 0 && dst == 0) {
      error = done_out == size ? "lz4: the frame goes on past the chunk's uncompressed size"
                               : "lz4: the frame is cut short";
      break;
    }
  }
  LZ4F_freeDecompressionContext(ctx);
  if (error.empty() && done_out != size)
    error = "lz4 gave " + std::to_string(done_out) + " bytes, not " + std::to_string(size);
  return error;
}

}  // namespace fusion::mcap
