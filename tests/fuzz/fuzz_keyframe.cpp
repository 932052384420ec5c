// libFuzzer target: mm::core::decode_keyframe (both codecs, spec.md 5.6) with
// the codec and a small frame size from the input's first bytes
// (fuzz_util.h), the payload after them.
#include <string>

#include "fuzz_decode.h"
#include "mm/core/keyframe_decoder.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using mm::fuzz::KeyframeParams;
  if (size < KeyframeParams::kSize) return 0;
  const KeyframeParams p = KeyframeParams::read(data);
  data += KeyframeParams::kSize;
  size -= KeyframeParams::kSize;
  // Plain: the residual planes, which the harness puts into a zstd frame.
  const mm::fuzz::HeapBytes payload =
      p.plain ? mm::fuzz::HeapBytes(mm::fuzz::zstd_frame(data, size)) : mm::fuzz::HeapBytes(data, size);
  mm::RgbImage image;
  std::string error;
  if (mm::core::decode_keyframe(p.codec, payload.data(), payload.size(), p.width, p.height, image, error)) {
    if (image.width != p.width || image.height != p.height ||
        image.pixels.size() != std::size_t(p.width) * std::size_t(p.height) * 3)
      mm::fuzz::fail("decode_keyframe returned a picture of the wrong size");
  } else if (error.empty() || !image.pixels.empty()) {
    mm::fuzz::fail("decode_keyframe failed without a message, or changed its output");
  }
  return 0;
}
