// The coded block list of a face (spec.md 3.6 and 4): each source's quadtree
// in depth-first Z order with split/present flags, block fields predicted
// from the previous block of the same source, residuals as signed varints in
// separate streams, all in one zstd frame (RFC 8878).
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "mm/bitstream/syntax.h"

namespace mm::bs {

// The order every decoder draws a face's blocks in: disparity ascending (far
// first), then source, then quadtree coding order. Sorting is stable and fully
// determined, so the order need not be sent.
void sort_into_drawing_order(std::vector<Block>& blocks, int max_block_log2);
bool drawn_before(const Block& a, const Block& b, int max_block_log2);

// Serialises the blocks (any order) of a face whose sources are width x
// height. Blocks of one source must not overlap and must each be a quadtree
// node of roots 1 << max_block_log2 in size.
std::vector<std::uint8_t> write_block_list(const Face& face, std::uint32_t width, std::uint32_t height,
                                           int zstd_level = 19);

// Parses what write_block_list wrote into face.blocks, in drawing order.
// Returns false with a message on malformed data; never reads out of bounds.
bool read_block_list(const std::uint8_t* data, std::size_t size, std::uint32_t width, std::uint32_t height,
                     Face& face, std::string& error);

}  // namespace mm::bs
