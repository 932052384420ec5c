// libFuzzer target: view synthesis (spec.md 5: block motion, compositing,
// hole fill) of a face whose blocks and parameters come from the input
// (fuzz_util.h), over patterned source images. Through a stream this code is
// rarely reached with new blocks: they sit in a zstd frame that mutations
// break. The canvas keeps its buffers between frames without clearing them
// all, so the view is made twice - into fresh scratch, and into scratch (and
// an output) left over from another view - and must come out the same.
#include <algorithm>
#include <span>
#include <string>

#include "fuzz_decode.h"
#include "mm/bitstream/block_list.h"
#include "mm/bitstream/byte_io.h"
#include "mm/core/synthesize.h"

namespace {

using mm::bs::ProjectiveParams;

// Any int64 read from the input, moved to the nearest value inside the
// bounds of spec.md 3.6.1 (values inside them are kept as they are).
ProjectiveParams read_params(mm::bs::ByteReader& r) {
  ProjectiveParams p;
  for (int i = 0; i < 9; ++i) {
    const std::int64_t limit = i % 3 == 2 ? mm::bs::kMaxProjectiveShift : mm::bs::kMaxProjectiveLinear;
    p.m[i] = std::clamp(std::int64_t(r.u64()), -limit, limit);
  }
  for (std::int64_t& e : p.e)
    e = std::clamp(std::int64_t(r.u64()), -mm::bs::kMaxProjectiveEpipole, mm::bs::kMaxProjectiveEpipole);
  return p;
}

mm::RgbImage pattern(int width, int height, int source) {
  mm::RgbImage img(width, height);
  for (std::size_t i = 0; i < img.pixels.size(); ++i)
    img.pixels[i] = std::uint8_t((i * 2654435761u) >> (13 + source));
  return img;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using mm::fuzz::BlockListParams;
  using mm::fuzz::SynthesisParams;
  if (size < BlockListParams::kSize + SynthesisParams::kSize) return 0;
  const BlockListParams p = BlockListParams::read(data);
  const SynthesisParams sp = SynthesisParams::read(data + BlockListParams::kSize, p.source_count);
  mm::bs::ByteReader r(data + BlockListParams::kSize + SynthesisParams::kSize,
                       size - BlockListParams::kSize - SynthesisParams::kSize);
  mm::bs::Face face;
  face.source_count = p.source_count;
  face.motion_model = p.motion_model;
  face.max_block_log2 = p.max_block_log2;
  face.resampling = sp.resampling;
  if (face.motion_model == 1)
    for (int s = 0; s < face.source_count; ++s)
      for (int j = 0; j < face.source_count; ++j)
        face.endpoints[std::size_t(s)][std::size_t(j)] = read_params(r);
  if (!r.ok()) return 0;
  const mm::fuzz::HeapBytes list =
      p.plain ? mm::fuzz::HeapBytes(mm::fuzz::block_list_from_plain(r.position(), r.remaining()))
              : mm::fuzz::HeapBytes(r.position(), r.remaining());
  std::string error;
  if (!mm::bs::read_block_list(list.data(), list.size(), p.width, p.height, face, error)) return 0;

  mm::RgbImage images[3];
  const mm::RgbImage* sources[3] = {};
  for (int s = 0; s < face.source_count; ++s) {
    images[s] = pattern(int(p.width), int(p.height), s);
    sources[s] = &images[s];
  }
  const std::span<const mm::RgbImage* const> span(sources, face.source_count);
  mm::core::SynthesisOptions options;
  options.resampling = sp.resampling ? mm::core::Resampling::bilinear : mm::core::Resampling::nearest;

  mm::core::SynthesisScratch fresh;
  mm::RgbImage view;
  mm::core::synthesize(face, span, mm::core::face_params(face, sp.t, nullptr, sp.t2), options, fresh, view);
  if (view.width != int(p.width) || view.height != int(p.height) ||
      view.pixels.size() != std::size_t(p.width) * p.height * 3)
    mm::fuzz::fail("synthesize made a view of the wrong size");

  // Another view first (t and t2 swapped, or t mirrored for an arc), then
  // this one again into what that left behind.
  const std::uint32_t other_t = face.source_count == 3 ? sp.t2 : mm::bs::kTOne - sp.t;
  mm::core::SynthesisScratch dirty;
  mm::RgbImage again;
  const std::uint32_t other_t2 = face.source_count == 3 ? sp.t : 0;
  mm::core::synthesize(face, span, mm::core::face_params(face, other_t, nullptr, other_t2), options, dirty,
                       again);
  mm::core::synthesize(face, span, mm::core::face_params(face, sp.t, nullptr, sp.t2), options, dirty, again);
  if (again.pixels != view.pixels) mm::fuzz::fail("a view depends on the scratch it was made in");
  return 0;
}
