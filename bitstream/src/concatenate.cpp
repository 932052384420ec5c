#include "mm/bitstream/concatenate.h"

#include <cstring>

#include "mm/bitstream/byte_io.h"
#include "mm/bitstream/stream.h"

namespace mm::bs {
namespace {

void put_u32(std::vector<std::uint8_t>& p, std::size_t at, std::uint32_t v) {
  for (int i = 0; i < 4; ++i) p[at + std::size_t(i)] = std::uint8_t(v >> (8 * i));
}

std::uint32_t get_u32(const std::uint8_t* p) {
  std::uint32_t v = 0;
  for (int i = 0; i < 4; ++i) v |= std::uint32_t(p[i]) << (8 * i);
  return v;
}

bool same_format(const SequenceHeader& a, const SequenceHeader& b) {
  return a.width == b.width && a.height == b.height && a.pixel_format == b.pixel_format &&
         a.colour_primaries == b.colour_primaries &&
         a.transfer_characteristics == b.transfer_characteristics &&
         a.matrix_coefficients == b.matrix_coefficients && a.full_range == b.full_range &&
         a.alpha == b.alpha &&
         std::uint64_t(a.frame_rate_num) * b.frame_rate_den ==
             std::uint64_t(b.frame_rate_num) * a.frame_rate_den;
}

}  // namespace

bool concatenate_streams(const std::vector<std::span<const std::uint8_t>>& segments,
                         std::vector<std::uint8_t>& out, std::string& error, std::size_t& failed_segment) {
  failed_segment = kNoSegment;
  if (segments.empty()) return error = "nothing to concatenate", false;
  std::vector<StreamMap> maps(segments.size());
  SequenceHeader joined;
  std::uint64_t frames = 0, nodes = 0, faces = 0;
  for (std::size_t s = 0; s < segments.size(); ++s) {
    std::string why;
    if (!scan_stream(segments[s].data(), segments[s].size(), maps[s], why))
      return failed_segment = s, error = why, false;
    const SequenceHeader& h = maps[s].header;
    // The records whose bytes are copied must parse, so that the joined
    // stream is no less valid than its segments (keyframe payloads are left
    // to the decoder, as in any stream).
    for (const ChunkRef& c : maps[s].nodes) {
      Node node;
      if (!read_node(c, node, why, h.alpha)) return failed_segment = s, error = why, false;
    }
    for (const ChunkRef& c : maps[s].faces) {
      Face face;
      if (!read_face(c, h, h.node_count, face, why)) return failed_segment = s, error = why, false;
    }
    for (const ChunkRef& c : maps[s].patches) {
      HolePatch patch;
      if (c.payload && !read_patch(c, h, patch, why)) return failed_segment = s, error = why, false;
    }
    if (s == 0) joined = h;
    if (!same_format(joined, h))
      return failed_segment = s,
             error =
                 "differs from the first segment in frame size, pixel format, colour description or "
                 "frame rate",
             false;
    frames += h.frame_count;
    nodes += h.node_count;
    faces += h.face_count;
  }
  if (frames > kMaxFrames || nodes > kMaxNodes || faces > kMaxFaces)
    return error = "the joined stream would exceed the format's limits (" + std::to_string(frames) +
                   " frames, " + std::to_string(nodes) + " nodes, " + std::to_string(faces) + " faces)",
           false;
  // Every face frame's t and params stay valid: they refer to the face's own
  // nodes, which keep their order.
  joined.frame_count = std::uint32_t(frames);
  joined.node_count = std::uint32_t(nodes);
  joined.face_count = std::uint32_t(faces);
  StreamWriter writer(joined);

  std::uint32_t frame_base = 0, node_base = 0, face_base = 0;
  for (std::size_t s = 0; s < segments.size(); ++s) {
    const std::uint8_t* data = segments[s].data();
    const StreamMap& map = maps[s];
    // scan_stream has checked the framing, so the walk needs no checks; the
    // records go out in the segment's own order, which already puts each
    // after the records it references.
    for (std::size_t pos = kFileHeaderSize; pos < segments[s].size();) {
      ByteReader r(data + pos, segments[s].size() - pos);
      const std::uint32_t size = r.u32();
      char type[4];
      std::memcpy(type, r.take(4), 4);
      const std::uint8_t* payload = r.take(size);
      pos += std::size_t(size) + 12;
      if (std::memcmp(type, "NODE", 4) == 0 || std::memcmp(type, "FACE", 4) == 0) {
        std::vector<std::uint8_t> p(payload, payload + size);
        const bool is_node = type[0] == 'N';
        const std::uint32_t id = get_u32(p.data()) + (is_node ? node_base : face_base);
        put_u32(p, 0, id);
        if (is_node) {
          put_u32(p, 4, get_u32(p.data() + 4) + frame_base);  // the informative frame_index
        } else {
          const std::uint8_t source_count = p[4];
          for (std::size_t k = 0; k < source_count; ++k)
            put_u32(p, 5 + 4 * k, get_u32(p.data() + 5 + 4 * k) + node_base);
        }
        writer.record(type, id, p);
      } else if (std::memcmp(type, "PTCH", 4) == 0) {
        std::vector<std::uint8_t> p(payload, payload + size);
        const std::uint32_t frame = get_u32(p.data()) + frame_base;
        put_u32(p, 0, frame);
        writer.record(type, frame, p);
        writer.raise_version_minor(data[9]);
      } else if (std::memcmp(type, "FRAM", 4) == 0) {
        FrameRecord f = map.frames[get_u32(payload)];
        f.frame_index += frame_base;
        f.ref_id += f.type == FrameType::node ? node_base : face_base;
        writer.frame(f);
      }
    }
    frame_base += map.header.frame_count;
    node_base += map.header.node_count;
    face_base += map.header.face_count;
  }
  out = writer.finish();
  return true;
}

}  // namespace mm::bs
