// The C API's pictures: reference-counted, each holding either the decoded
// image itself (the library's buffers) or a buffer from the caller's
// allocator (MmdecPicAllocator), released when the last reference goes,
// which may be after the context is closed.
#pragma once

#include <cstddef>
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "frame_schedule.h"
#include "mm/common/image.h"
#include "mmdec/mmdec.h"
#include "picture_pool.h"

namespace mm::dec::api {

// The part of MmdecPicture that programs built against version 0.1.0 have:
// what the functions of that version may write. It ends with `ref`, not where
// `timestamp` starts: on 32-bit targets (wasm32, ARM32) padding aligns the
// 64-bit timestamp, and that padding is not the old program's.
inline constexpr std::size_t kPictureV1Size = offsetof(MmdecPicture, ref) + sizeof(void*);

// Hands `image` out as `out` (every field written). Returns 0 or a negative
// error code with a message in `error` (out of memory, the allocator's
// failure or its broken contract).
// `alpha` (a stream with alpha, output_alpha set): width * height values
// interleaved as an MMDEC_PIXEL_RGBA32 picture; null: RGB24.
// Buffers come from and go back to `pool` when it is given.
int make_picture(RgbImage&& image, const MmdecPicAllocator& allocator, std::uint32_t frame_index,
                 const PacketProps& props, MmdecPicture& out, std::string& error,
                 const std::vector<std::uint8_t>* alpha = nullptr,
                 const std::shared_ptr<PicturePool>& pool = nullptr);
int add_reference(MmdecPicture& dst, const MmdecPicture& src);
// Drops p's reference and clears the fields up to `ref`.
void drop_reference(MmdecPicture& p);

}  // namespace mm::dec::api
