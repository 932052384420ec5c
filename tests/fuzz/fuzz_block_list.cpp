// libFuzzer target: mm::bs::read_block_list (spec.md 4) with face
// parameters from the input's first bytes (fuzz_util.h). What it accepts
// must survive a round trip: written again and read back it gives the same
// blocks in the same order.
#include <string>

#include "fuzz_decode.h"
#include "mm/bitstream/block_list.h"

namespace {

mm::bs::Face empty_face(const mm::fuzz::BlockListParams& p) {
  mm::bs::Face f;
  f.source_count = p.source_count;
  f.motion_model = p.motion_model;
  f.max_block_log2 = p.max_block_log2;
  return f;
}

bool same(const mm::bs::Block& a, const mm::bs::Block& b) {
  return a.x == b.x && a.y == b.y && a.size_log2 == b.size_log2 && a.source == b.source &&
         a.has_quadratic == b.has_quadratic && a.linear_x == b.linear_x && a.linear_y == b.linear_y &&
         a.quadratic_x == b.quadratic_x && a.quadratic_y == b.quadratic_y && a.disparity == b.disparity &&
         a.parallax == b.parallax;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using mm::fuzz::BlockListParams;
  if (size < BlockListParams::kSize) return 0;
  const BlockListParams p = BlockListParams::read(data);
  data += BlockListParams::kSize;
  size -= BlockListParams::kSize;
  const mm::fuzz::HeapBytes list = p.plain ? mm::fuzz::HeapBytes(mm::fuzz::block_list_from_plain(data, size))
                                           : mm::fuzz::HeapBytes(data, size);
  mm::bs::Face face = empty_face(p);
  std::string error;
  if (!mm::bs::read_block_list(list.data(), list.size(), p.width, p.height, face, error)) {
    if (error.empty()) mm::fuzz::fail("read_block_list failed without a message");
    return 0;
  }
  // zstd level 1: the round trip checks the coding, not the compression.
  const std::vector<std::uint8_t> again = mm::bs::write_block_list(face, p.width, p.height, 1);
  mm::bs::Face back = empty_face(p);
  if (!mm::bs::read_block_list(again.data(), again.size(), p.width, p.height, back, error))
    mm::fuzz::fail("a block list read back fails after writing it again");
  if (back.blocks.size() != face.blocks.size()) mm::fuzz::fail("the round trip changes the block count");
  for (std::size_t i = 0; i < face.blocks.size(); ++i)
    if (!same(back.blocks[i], face.blocks[i])) mm::fuzz::fail("the round trip changes a block");
  return 0;
}
