// Where the chunks of a stream are (its framing only: size, type, the
// payload's first u32), for tests that cut or feed streams at chunk edges.
#pragma once

#include <cstdint>
#include <cstring>
#include <string>
#include <vector>

namespace mm::testing {

struct ChunkPlace {
  std::string type;
  std::size_t offset = 0, end = 0;  // [offset, end) in the stream
  std::uint32_t id = 0;             // records: the first u32 of the payload
};

// The chunks of a stream whose framing is valid, in stream order.
inline std::vector<ChunkPlace> chunk_places(const std::vector<std::uint8_t>& b) {
  auto le32 = [&](std::size_t at) {
    return std::uint32_t(b[at]) | std::uint32_t(b[at + 1]) << 8 | std::uint32_t(b[at + 2]) << 16 |
           std::uint32_t(b[at + 3]) << 24;
  };
  std::vector<ChunkPlace> out;
  for (std::size_t pos = 12; pos + 12 <= b.size(); pos += 12 + le32(pos)) {
    ChunkPlace c;
    c.type.assign(reinterpret_cast<const char*>(&b[pos + 4]), 4);
    c.offset = pos;
    c.end = pos + 12 + le32(pos);
    c.id = le32(pos) >= 4 ? le32(pos + 8) : 0;
    out.push_back(c);
  }
  return out;
}

// The first chunk of `type` (a record: with id `id`); an empty place if
// there is none.
inline ChunkPlace find_chunk(const std::vector<std::uint8_t>& b, const std::string& type,
                             const std::int64_t id = -1) {
  for (const ChunkPlace& c : chunk_places(b))
    if (c.type == type && (id < 0 || c.id == id)) return c;
  return {};
}

}  // namespace mm::testing
