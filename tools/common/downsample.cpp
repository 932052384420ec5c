#include "common/downsample.h"

#include <stdexcept>
#include <string>
#include <vector>

namespace mm::cli {

RgbImage box_downsample(const RgbImage& image, int k) {
  if (k < 1 || image.width % k || image.height % k)
    throw std::invalid_argument("--downsample " + std::to_string(k) + " does not divide the frame size " +
                                std::to_string(image.width) + "x" + std::to_string(image.height));
  if (k == 1) return image;
  RgbImage out(image.width / k, image.height / k);
  const std::uint32_t area = std::uint32_t(k * k);
  std::vector<std::uint32_t> sums(std::size_t(out.width) * 3);
  for (int y = 0; y < out.height; ++y) {
    std::fill(sums.begin(), sums.end(), 0u);
    for (int j = 0; j < k; ++j) {
      const std::uint8_t* row = image.at(0, y * k + j);
      for (int x = 0; x < image.width; ++x)
        for (int c = 0; c < 3; ++c) sums[std::size_t(x / k) * 3 + std::size_t(c)] += row[x * 3 + c];
    }
    std::uint8_t* o = out.at(0, y);
    for (std::size_t i = 0; i < sums.size(); ++i) o[i] = std::uint8_t((sums[i] + area / 2) / area);
  }
  return out;
}

}  // namespace mm::cli
