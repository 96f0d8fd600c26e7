// zstd and LZ4 (frame format, as MCAP requires) for chunk records.
#include <lz4frame.h>
#include <zstd.h>

#include "bytes.hpp"

namespace vacgrasp::mcap::detail {

void compress(Compression compression, int level, const std::vector<std::uint8_t>& in,
              std::vector<std::uint8_t>& out) {
  switch (compression) {
    case Compression::None:
      out = in;
      return;
    case Compression::Zstd: {
      out.resize(ZSTD_compressBound(in.size()));
      const std::size_t n = ZSTD_compress(out.data(), out.size(), in.data(), in.size(), level);
      if (ZSTD_isError(n)) throw McapError(std::string("zstd compression failed: ") + ZSTD_getErrorName(n));
      out.resize(n);
      return;
    }
    case Compression::Lz4: {
      LZ4F_preferences_t prefs{};
      prefs.frameInfo.contentSize = in.size();
      prefs.compressionLevel = level > 1 ? level : 0;
      out.resize(LZ4F_compressFrameBound(in.size(), &prefs));
      const std::size_t n = LZ4F_compressFrame(out.data(), out.size(), in.data(), in.size(), &prefs);
      if (LZ4F_isError(n)) throw McapError(std::string("lz4 compression failed: ") + LZ4F_getErrorName(n));
      out.resize(n);
      return;
    }
  }
}

void decompress(Compression compression, const std::uint8_t* in, std::size_t in_size, std::size_t size,
                std::vector<std::uint8_t>& out, const std::string& file, std::uint64_t offset) {
  out.resize(size);
  switch (compression) {
    case Compression::None:
      if (in_size != size)
        throw McapError(file, offset, "uncompressed chunk holds " + std::to_string(in_size) +
                                          " bytes but its header says " + std::to_string(size));
      if (size) std::memcpy(out.data(), in, size);
      return;
    case Compression::Zstd: {
      const std::size_t n = ZSTD_decompress(out.data(), out.size(), in, in_size);
      if (ZSTD_isError(n)) throw McapError(file, offset, std::string("zstd decompression failed: ") + ZSTD_getErrorName(n));
      if (n != size)
        throw McapError(file, offset, "zstd chunk decompressed to " + std::to_string(n) + " bytes, header says " + std::to_string(size));
      return;
    }
    case Compression::Lz4: {
      LZ4F_dctx* dctx = nullptr;
      if (LZ4F_isError(LZ4F_createDecompressionContext(&dctx, LZ4F_VERSION)))
        throw McapError(file, offset, "lz4: cannot create a decompression context");
      std::size_t produced = 0, consumed = 0;
      std::size_t status = 1;
      while (status != 0 && consumed < in_size) {
        std::size_t dst = size - produced, src = in_size - consumed;
        status = LZ4F_decompress(dctx, out.data() + produced, &dst, in + consumed, &src, nullptr);
        if (LZ4F_isError(status)) {
          LZ4F_freeDecompressionContext(dctx);
          throw McapError(file, offset, std::string("lz4 decompression failed: ") + LZ4F_getErrorName(status));
        }
        produced += dst;
        consumed += src;
        if (dst == 0 && src == 0) break;  // no progress: output full or input malformed
      }
      LZ4F_freeDecompressionContext(dctx);
      if (status != 0 || produced != size)
        throw McapError(file, offset, "lz4 chunk decompressed to " + std::to_string(produced) +
                                          " bytes (frame " + (status == 0 ? "complete" : "incomplete") +
                                          "), header says " + std::to_string(size));
      return;
    }
  }
}

}  // namespace vacgrasp::mcap::detail
