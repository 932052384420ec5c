#include "picture_pool.h"

#include <new>
#include <utility>

namespace mm::dec {

PicturePool::PicturePool() {
  try {
    idle_.reserve(kMaxIdle);
  } catch (const std::bad_alloc&) {
    // A pool that keeps nothing: give() frees every buffer.
  }
}

std::vector<std::uint8_t> PicturePool::take(std::size_t bytes) {
  {
    std::lock_guard lock(mutex_);
    for (std::size_t k = 0; k < idle_.size(); ++k)
      if (idle_[k].size() == bytes) {
        std::vector<std::uint8_t> pixels = std::move(idle_[k]);
        idle_.erase(idle_.begin() + std::ptrdiff_t(k));
        return pixels;
      }
  }
  return std::vector<std::uint8_t>(bytes);
}

RgbImage PicturePool::take_image(int width, int height) {
  RgbImage image;
  image.pixels = take(std::size_t(width) * std::size_t(height) * 3);
  image.width = width;
  image.height = height;
  return image;
}

void PicturePool::give(std::vector<std::uint8_t>&& pixels) noexcept {
  std::vector<std::uint8_t> dropped;  // declared first: freed after the lock is released
  std::lock_guard lock(mutex_);
  if (idle_.size() >= kMaxIdle || pixels.empty() || idle_.capacity() < kMaxIdle) {
    dropped = std::move(pixels);
    return;
  }
  idle_.push_back(std::move(pixels));  // within the reserved capacity: cannot throw
}

}  // namespace mm::dec
