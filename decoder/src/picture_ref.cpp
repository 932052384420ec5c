#include "picture_ref.h"

#include <algorithm>
#include <atomic>
#include <cerrno>
#include <cstring>
#include <memory>
#include <new>
#include <string>

namespace mm::dec::api {
namespace {

struct PictureRef {
  std::atomic<int> refs{1};
  RgbImage image;                     // the library's buffer: the pixels themselves
  MmdecPicAllocator allocator{};      // the caller's buffer: who releases it, and
  MmdecPicture allocated{};           // the fields as alloc_picture left them
  std::shared_ptr<PicturePool> pool;  // where the library's buffer goes back
};

bool aligned(std::uintptr_t v) {
  return v % MMDEC_PICTURE_ALIGNMENT == 0;
}

std::string size_text(const MmdecPicture& p) {
  return std::to_string(p.width) + "x" + std::to_string(p.height);
}

}  // namespace

int make_picture(RgbImage&& image, const MmdecPicAllocator& allocator, std::uint32_t frame_index,
                 const PacketProps& props, MmdecPicture& out, std::string& error,
                 const std::vector<std::uint8_t>* alpha, const std::shared_ptr<PicturePool>& pool) {
  // RGBA32: the pixels interleaved with alpha, in the image's own buffer.
  const std::size_t channels = alpha ? 4 : 3;
  if (alpha) {
    std::vector<std::uint8_t> rgba =
        pool ? pool->take(alpha->size() * 4) : std::vector<std::uint8_t>(alpha->size() * 4);
    for (std::size_t i = 0; i < alpha->size(); ++i) {
      std::copy_n(&image.pixels[3 * i], 3, &rgba[4 * i]);
      rgba[4 * i + 3] = (*alpha)[i];
    }
    std::swap(image.pixels, rgba);
    if (pool) pool->give(std::move(rgba));
  }
  MmdecPicture pic;
  std::memset(&pic, 0, sizeof pic);
  pic.width = std::uint32_t(image.width);
  pic.height = std::uint32_t(image.height);
  pic.format = alpha ? MMDEC_PIXEL_RGBA32 : MMDEC_PIXEL_RGB24;
  pic.frame_index = frame_index;
  pic.timestamp = props.timestamp;
  pic.user_data = props.user_data;
  const std::size_t row = std::size_t(image.width) * channels;
  // Allocated before the caller's buffer, so that running out of memory
  // cannot lose it.
  std::unique_ptr<PictureRef> ref(new (std::nothrow) PictureRef);
  if (!ref) {
    error = "out of memory allocating a " + size_text(pic) + " picture";
    return MMDEC_ERR(ENOMEM);
  }
  if (!allocator.alloc_picture) {
    ref->image = std::move(image);
    ref->pool = pool;
    pic.data = ref->image.pixels.data();
    pic.stride = std::ptrdiff_t(row);
  } else {
    const int rc = allocator.alloc_picture(&pic, allocator.cookie);
    if (rc != 0) {
      error = rc == MMDEC_ERR(ENOMEM) ? "out of memory allocating a " + size_text(pic) +
                                            " picture (the picture allocator returned ENOMEM)"
                                      : "the picture allocator failed for a " + size_text(pic) +
                                            " picture (returned " + std::to_string(rc) + ")";
      return rc < 0 ? rc : MMDEC_ERR(EINVAL);
    }
    if (!pic.data || pic.stride < std::ptrdiff_t(row) ||
        !aligned(reinterpret_cast<std::uintptr_t>(pic.data)) || !aligned(std::uintptr_t(pic.stride))) {
      allocator.release_picture(&pic, allocator.cookie);
      error =
          "the picture allocator's buffer breaks its contract (data and stride multiples of 64, stride >= " +
          std::to_string(row) + ")";
      return MMDEC_ERR(EINVAL);
    }
    for (std::size_t y = 0; y < std::size_t(image.height); ++y)
      std::copy_n(image.pixels.data() + y * row, row, pic.data + std::ptrdiff_t(y) * pic.stride);
    ref->allocator = allocator;
    ref->allocated = pic;
    if (pool) pool->give(std::move(image.pixels));
  }
  pic.ref = ref.release();
  out = pic;
  return 0;
}

int add_reference(MmdecPicture& dst, const MmdecPicture& src) {
  static_cast<PictureRef*>(src.ref)->refs.fetch_add(1, std::memory_order_relaxed);
  dst = src;
  return 0;
}

void drop_reference(MmdecPicture& p) {
  auto* ref = static_cast<PictureRef*>(p.ref);
  // acq_rel: the last holder sees every write the others made to the pixels.
  if (ref && ref->refs.fetch_sub(1, std::memory_order_acq_rel) == 1) {
    if (ref->allocator.release_picture)
      ref->allocator.release_picture(&ref->allocated, ref->allocator.cookie);
    else if (ref->pool)
      ref->pool->give(std::move(ref->image.pixels));
    delete ref;
  }
  std::memset(&p, 0, kPictureV1Size);
}

}  // namespace mm::dec::api
