#include "mm/bitstream/alpha_mask.h"

#include <zstd.h>

namespace mm::bs {

std::vector<std::uint8_t> encode_alpha_mask(const std::vector<std::uint8_t>& mask, int width, int height,
                                            int zstd_level) {
  const std::size_t row = (std::size_t(width) + 7) / 8;
  std::vector<std::uint8_t> bits(row * std::size_t(height), 0);
  for (int y = 0; y < height; ++y)
    for (int x = 0; x < width; ++x)
      if (mask[std::size_t(y) * std::size_t(width) + std::size_t(x)])
        bits[std::size_t(y) * row + std::size_t(x) / 8] |= std::uint8_t(0x80u >> (x % 8));
  std::vector<std::uint8_t> packed(ZSTD_compressBound(bits.size()));
  const std::size_t n = ZSTD_compress(packed.data(), packed.size(), bits.data(), bits.size(), zstd_level);
  packed.resize(ZSTD_isError(n) ? 0 : n);
  return packed;
}

bool decode_alpha_mask(const std::uint8_t* data, std::size_t size, int width, int height,
                       std::vector<std::uint8_t>& mask, std::string& error) {
  const std::size_t row = (std::size_t(width) + 7) / 8, expected = row * std::size_t(height);
  if (size == 0 || ZSTD_findFrameCompressedSize(data, size) != size)
    return error = "alpha mask is not exactly one zstd frame", false;
  if (ZSTD_getFrameContentSize(data, size) != expected)
    return error = "alpha mask zstd frame does not declare ceil(width / 8) * height bytes", false;
  std::vector<std::uint8_t> bits(expected);
  const std::size_t got = ZSTD_decompress(bits.data(), bits.size(), data, size);
  if (ZSTD_isError(got) || got != expected) return error = "alpha mask zstd frame is corrupt", false;
  mask.resize(std::size_t(width) * std::size_t(height));
  for (int y = 0; y < height; ++y)
    for (int x = 0; x < width; ++x)
      mask[std::size_t(y) * std::size_t(width) + std::size_t(x)] =
          (bits[std::size_t(y) * row + std::size_t(x) / 8] >> (7 - x % 8)) & 1 ? 255 : 0;
  return true;
}

}  // namespace mm::bs
