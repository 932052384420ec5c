#include "mm/bitstream/concatenate.h"

#include <cstring>

#include "mm/bitstream/byte_io.h"
#include "mm/bitstream/predicted_keyframe.h"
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

// Where node() (spec.md 3.5) keeps keyframe_codec and where its payload,
// whose first field is a predicted keyframe's ref_node_id, starts.
constexpr std::size_t kNodeCodecOffset = 144, kNodePayloadOffset = 149;

// A predicted keyframe whose payload holds at least its ref_node_id (a
// shorter one fails when decoded, in the joined stream as in its segment).
bool names_reference(const std::vector<std::uint8_t>& node) {
  if (node.size() < kNodePayloadOffset || node[kNodeCodecOffset] != kKeyframePredicted) return false;
  const std::uint32_t payload_size = get_u32(node.data() + kNodeCodecOffset + 1);
  return payload_size >= 4 && node.size() >= kNodePayloadOffset + 4;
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

// Scans segment `s` and parses every record whose bytes will be copied, so
// that the joined stream is no less valid than its segments (keyframe
// payloads are left to the decoder, as in any stream).
bool check_segment(std::span<const std::uint8_t> segment, StreamMap& map, std::string& error) {
  if (!scan_stream(segment.data(), segment.size(), map, error)) return false;
  const SequenceHeader& h = map.header;
  for (const ChunkRef& c : map.nodes) {
    Node node;
    if (!read_node(c, node, error, h.alpha)) return false;
  }
  for (const ChunkRef& c : map.faces) {
    Face face;
    if (!read_face(c, h, h.node_count, face, error)) return false;
  }
  for (const ChunkRef& c : map.geometries) {
    NodeGeometry g;
    if (c.payload && !read_geometry(c, h, g, error)) return false;
  }
  for (const ChunkRef& c : map.patches) {
    HolePatch patch;
    if (c.payload && !read_patch(c, h, patch, error)) return false;
  }
  return true;
}

// Where a segment's ids start in the joined stream.
struct IdBase {
  std::uint32_t frame = 0, node = 0, face = 0;
};

// The NODE, FACE or GEOM payload with its ids moved by `base` (a GEOM's
// arithmetic-coded part names no id and is copied as it is).
std::vector<std::uint8_t> renumbered_record(const char* type, const std::uint8_t* payload, std::uint32_t size,
                                            const IdBase& base) {
  std::vector<std::uint8_t> p(payload, payload + size);
  const bool is_node = type[0] == 'N', is_geometry = type[0] == 'G';
  put_u32(p, 0, get_u32(p.data()) + (is_node || is_geometry ? base.node : base.face));
  if (is_geometry) return p;
  if (is_node) {
    put_u32(p, 4, get_u32(p.data() + 4) + base.frame);  // the informative frame_index
    // A predicted keyframe names its reference inside its keyframe payload.
    if (names_reference(p))
      put_u32(p, kNodePayloadOffset, get_u32(p.data() + kNodePayloadOffset) + base.node);
  } else {
    const std::uint8_t source_count = p[4];
    for (std::size_t k = 0; k < source_count; ++k)
      put_u32(p, 5 + 4 * k, get_u32(p.data() + 5 + 4 * k) + base.node);
  }
  return p;
}

// Copies a checked segment's records into `writer`, ids moved by `base`.
// scan_stream has checked the framing, so the walk needs no checks; the
// records go out in the segment's own order, which already puts each after
// the records it references. Every face frame's t and params stay valid:
// they refer to the face's own nodes, which keep their order.
void append_segment(std::span<const std::uint8_t> segment, const StreamMap& map, const IdBase& base,
                    StreamWriter& writer) {
  const std::uint8_t* data = segment.data();
  for (std::size_t pos = kFileHeaderSize; pos < segment.size();) {
    ByteReader r(data + pos, segment.size() - pos);
    const std::uint32_t size = r.u32();
    char type[4];
    std::memcpy(type, r.take(4), 4);
    const std::uint8_t* payload = r.take(size);
    pos += std::size_t(size) + 12;
    if (std::memcmp(type, "NODE", 4) == 0 || std::memcmp(type, "FACE", 4) == 0 ||
        std::memcmp(type, "GEOM", 4) == 0) {
      const std::vector<std::uint8_t> p = renumbered_record(type, payload, size, base);
      writer.record(type, get_u32(p.data()), p);
      if (type[0] == 'G') writer.raise_version_major(kVersionMajorGeometry);
      if (type[0] == 'N' && names_reference(p))
        writer.raise_version_minor_geometry(kVersionMinorPredictedKeyframes);
    } else if (std::memcmp(type, "PTCH", 4) == 0) {
      std::vector<std::uint8_t> p(payload, payload + size);
      const std::uint32_t frame = get_u32(p.data()) + base.frame;
      put_u32(p, 0, frame);
      writer.record(type, frame, p);
      writer.raise_version_minor(data[9]);
    } else if (std::memcmp(type, "RESD", 4) == 0) {
      std::vector<std::uint8_t> p(payload, payload + size);
      const std::uint32_t frame = get_u32(p.data()) + base.frame;
      put_u32(p, 0, frame);
      writer.record(type, frame, p);
      writer.raise_version_major(kVersionMajorGeometry);
      writer.raise_version_minor_geometry(kVersionMinorPredictedKeyframes);
    } else if (std::memcmp(type, "FRAM", 4) == 0) {
      FrameRecord f = map.frames[get_u32(payload)];
      f.frame_index += base.frame;
      f.ref_id += f.type == FrameType::node ? base.node : base.face;
      writer.frame(f);
    }
  }
}

}  // namespace

bool concatenate_streams(const std::vector<std::span<const std::uint8_t>>& segments,
                         std::vector<std::uint8_t>& out, std::string& error, std::size_t& failed_segment) {
  failed_segment = kNoSegment;
  if (segments.empty()) return error = "nothing to concatenate", false;
  std::vector<StreamMap> maps(segments.size());
  std::uint64_t frames = 0, nodes = 0, faces = 0;
  for (std::size_t s = 0; s < segments.size(); ++s) {
    if (!check_segment(segments[s], maps[s], error)) return failed_segment = s, false;
    const SequenceHeader& h = maps[s].header;
    if (!same_format(maps[0].header, h))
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
  SequenceHeader joined = maps[0].header;
  joined.frame_count = std::uint32_t(frames);
  joined.node_count = std::uint32_t(nodes);
  joined.face_count = std::uint32_t(faces);
  StreamWriter writer(joined);
  IdBase base;
  for (std::size_t s = 0; s < segments.size(); ++s) {
    append_segment(segments[s], maps[s], base, writer);
    base.frame += maps[s].header.frame_count;
    base.node += maps[s].header.node_count;
    base.face += maps[s].header.face_count;
  }
  out = writer.finish();
  return true;
}

}  // namespace mm::bs
