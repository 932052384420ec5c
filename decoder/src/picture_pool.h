// Pixel buffers of pictures the caller has released, kept for the next
// pictures of the same size: a player decoding frame after frame then
// reuses a few buffers instead of asking the system for (and faulting in,
// and zeroing) a whole frame each time. Shared by a context and its
// pictures, so a picture released after mmdec_close() still has a home.
#pragma once

#include <cstddef>
#include <cstdint>
#include <mutex>
#include <vector>

#include "mm/common/image.h"

namespace mm::dec {

class PicturePool {
 public:
  PicturePool();
  // A buffer of `bytes` bytes whose contents are undefined (a reused one, or
  // a new one).
  std::vector<std::uint8_t> take(std::size_t bytes);
  // An RGB image of width x height on such a buffer.
  RgbImage take_image(int width, int height);
  // Keeps `pixels` for a later take() of its size, or frees it when the pool
  // already holds enough. Never throws.
  void give(std::vector<std::uint8_t>&& pixels) noexcept;

 private:
  // A player holds a frame or two while it decodes the next; more than this
  // many idle buffers is memory nobody is about to use.
  static constexpr std::size_t kMaxIdle = 4;
  std::mutex mutex_;
  std::vector<std::vector<std::uint8_t>> idle_;
};

}  // namespace mm::dec
