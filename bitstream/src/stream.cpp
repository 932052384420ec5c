#include "mm/bitstream/stream.h"

#include <algorithm>
#include <cstring>

#include "mm/bitstream/block_list.h"
#include "mm/bitstream/byte_io.h"
#include "mm/bitstream/crc32.h"
#include "mm/bitstream/node_geometry.h"
#include "mm/bitstream/predicted_keyframe.h"

namespace mm::bs {
namespace {

void write_projective(ByteWriter& w, const ProjectiveParams& p) {
  for (std::int64_t v : p.m) w.u64(std::uint64_t(v));
  for (std::int64_t v : p.e) w.u64(std::uint64_t(v));
}

bool read_projective(ByteReader& r, ProjectiveParams& p) {
  for (std::int64_t& v : p.m) v = std::int64_t(r.u64());
  for (std::int64_t& v : p.e) v = std::int64_t(r.u64());
  return r.ok() && projective_params_valid(p);
}

// The smallest FRAM chunk: 12 bytes of framing and a 21-byte payload.
constexpr std::uint64_t kMinFrameChunk = 33;

bool type_is(const ChunkRef& c, const char* t) {
  return std::memcmp(c.type.data(), t, 4) == 0;
}

std::string type_name(const std::array<char, 4>& t) {
  std::string s;
  for (char ch : t) s += (ch >= 32 && ch < 127) ? ch : '?';
  return s;
}

void write_header_fields(ByteWriter& w, const SequenceHeader& h) {
  w.u32(h.width);
  w.u32(h.height);
  w.u8(h.pixel_format);
  w.u8(h.colour_primaries);
  w.u8(h.transfer_characteristics);
  w.u8(h.matrix_coefficients);
  w.u8(h.full_range);
  w.u32(h.frame_rate_num);
  w.u32(h.frame_rate_den);
  w.u32(h.frame_count);
  w.u32(h.node_count);
  w.u32(h.face_count);
  w.u32(h.alpha ? kSeqFlagAlpha : 0);  // flags (reserved_flags in version 1.0)
}

bool read_header_fields(ByteReader& r, SequenceHeader& h, std::string& error) {
  h.width = r.u32();
  h.height = r.u32();
  h.pixel_format = std::uint8_t(r.u8());
  h.colour_primaries = std::uint8_t(r.u8());
  h.transfer_characteristics = std::uint8_t(r.u8());
  h.matrix_coefficients = std::uint8_t(r.u8());
  h.full_range = std::uint8_t(r.u8());
  h.frame_rate_num = r.u32();
  h.frame_rate_den = r.u32();
  h.frame_count = r.u32();
  h.node_count = r.u32();
  h.face_count = r.u32();
  const std::uint32_t flags = r.u32();
  if (!r.ok() || r.remaining() != 0) return error = "SEQH has the wrong size", false;
  if (h.width < 1 || h.height < 1 || h.width > kMaxDimension || h.height > kMaxDimension)
    return error = "SEQH: frame size " + std::to_string(h.width) + "x" + std::to_string(h.height) +
                   " is outside 1..16384",
           false;
  if (h.pixel_format != 0)
    return error = "SEQH: unknown pixel_format " + std::to_string(h.pixel_format), false;
  if (h.full_range > 1) return error = "SEQH: full_range must be 0 or 1", false;
  if (h.frame_rate_num == 0 || h.frame_rate_den == 0)
    return error = "SEQH: frame rate must be positive", false;
  if (h.frame_count < 1 || h.frame_count > kMaxFrames) return error = "SEQH: frame_count out of range", false;
  if (h.node_count < 1 || h.node_count > kMaxNodes) return error = "SEQH: node_count out of range", false;
  if (h.face_count > kMaxFaces) return error = "SEQH: face_count out of range", false;
  if ((flags & ~kSeqFlagAlpha) != 0) return error = "SEQH: reserved_flags must be zero", false;
  h.alpha = (flags & kSeqFlagAlpha) != 0;
  return true;
}

}  // namespace

std::string describe(const ChunkRef& chunk, std::uint32_t id) {
  return type_name(chunk.type) + " #" + std::to_string(id) + " at offset " + std::to_string(chunk.offset);
}

StreamWriter::StreamWriter(const SequenceHeader& header) : header_(header) {
  bytes_.assign(kSignature.begin(), kSignature.end());
  bytes_.push_back(kVersionMajor);
  bytes_.push_back(kVersionMinor);
  bytes_.push_back(0);
  bytes_.push_back(0);
  ByteWriter w;
  write_header_fields(w, header);
  chunk("SEQH", 0, w.data(), false);
  if (header.alpha) raise_version_minor(kVersionMinorAlpha);  // spec.md 10
}

void StreamWriter::chunk(const char* type, std::uint32_t id, const std::vector<std::uint8_t>& payload,
                         bool indexed) {
  if (indexed) {
    IndexEntry e;
    std::memcpy(e.type.data(), type, 4);
    e.id = id;
    e.offset = bytes_.size();
    index_.push_back(e);
  }
  // Written in place (no staging buffer), which also keeps GCC 12 at -O3
  // from a false -Wstringop-overflow on the small inserts.
  const std::size_t start = bytes_.size();
  bytes_.resize(start + 12 + payload.size());
  std::uint8_t* p = bytes_.data() + start;
  const auto size = std::uint32_t(payload.size());
  for (int i = 0; i < 4; ++i) p[i] = std::uint8_t(size >> (8 * i));
  std::memcpy(p + 4, type, 4);
  if (!payload.empty()) std::memcpy(p + 8, payload.data(), payload.size());
  const std::uint32_t crc = crc32(p + 4, payload.size() + 4);
  for (int i = 0; i < 4; ++i) p[8 + payload.size() + std::size_t(i)] = std::uint8_t(crc >> (8 * i));
}

void StreamWriter::node(const Node& n) {
  ByteWriter w;
  w.u32(n.node_id);
  w.u32(n.frame_index);
  w.f64(n.camera.fx);
  w.f64(n.camera.fy);
  w.f64(n.camera.cx);
  w.f64(n.camera.cy);
  for (double v : n.camera.cam_to_world) w.f64(v);
  w.u32(std::uint32_t(n.lattice_col));
  w.u32(std::uint32_t(n.lattice_row));
  w.u8(n.keyframe_codec);
  w.u32(std::uint32_t(n.payload.size()));
  w.bytes(n.payload);
  if (header_.alpha) {
    w.u32(std::uint32_t(n.alpha.size()));
    w.bytes(n.alpha);
  }
  chunk("NODE", n.node_id, w.data());
  if (n.keyframe_codec == kKeyframePredicted) raise_version_minor_geometry(kVersionMinorPredictedKeyframes);
}

void StreamWriter::face(const Face& f, int zstd_level) {
  ByteWriter w;
  w.u32(f.face_id);
  w.u8(f.source_count);
  for (int s = 0; s < f.source_count; ++s) w.u32(f.node_ids[std::size_t(s)]);
  w.u8(f.motion_model);
  w.u8(f.resampling);
  // A planar face's blocks are its nodes' geometry: it has no block list
  // and no quadtree of its own.
  const bool planar = f.motion_model == kMotionModelPlanar;
  w.u8(planar ? 0 : f.max_block_log2);
  if (uses_projective_params(f.motion_model))
    for (int s = 0; s < f.source_count; ++s)
      for (int j = 0; j < f.source_count; ++j)
        write_projective(w, f.endpoints[std::size_t(s)][std::size_t(j)]);
  if (!planar) w.bytes(write_block_list(f, header_.width, header_.height, zstd_level));
  chunk("FACE", f.face_id, w.data());
  face_params_[f.face_id] = face_param_state(f);
}

void StreamWriter::record(const char* type, std::uint32_t id, const std::vector<std::uint8_t>& payload) {
  chunk(type, id, payload);
  if (std::memcmp(type, "FACE", 4) == 0) face_params_[id] = face_param_state(payload.data(), payload.size());
}

void StreamWriter::geometry(const NodeGeometry& g) {
  chunk("GEOM", g.node_id, write_geometry(g, header_.width, header_.height));
  raise_version_major(kVersionMajorGeometry);
}

void StreamWriter::frame(const FrameRecord& fr) {
  ByteWriter w;
  w.u32(fr.frame_index);
  w.u8(std::uint8_t(fr.type));
  w.u32(fr.ref_id);
  w.u32(fr.type == FrameType::face ? fr.t : 0);
  w.u32(fr.type == FrameType::face ? fr.t2 : 0);
  // The params are coded when asked for and representable (a version 2
  // stream, a face with params for every source, residuals on the steps);
  // raw otherwise, so what is written is always exactly fr.projective.
  const std::size_t count = fr.projective.size();
  FaceParamState* state = nullptr;
  if (fr.type == FrameType::face && count > 0 && std::uint64_t(fr.t) + fr.t2 <= 65536u) {
    const auto it = face_params_.find(fr.ref_id);
    if (it != face_params_.end() && it->second.usable && std::size_t(it->second.source_count) == count)
      state = &it->second;
  }
  std::vector<std::uint8_t> coded;
  const bool code = fr.params_coded && state && bytes_[8] >= kVersionMajorGeometry &&
                    write_coded_params(*state, fr.t, fr.t2, fr.projective.data(), fr.param_shifts, coded);
  w.u8(std::uint32_t(count) | (code ? kParamsCodedFlag : 0u));
  if (code) {
    w.u32(std::uint32_t(coded.size()));
    w.bytes(coded);
    raise_version_minor_geometry(kVersionMinorCodedParams);
  } else {
    for (const ProjectiveParams& p : fr.projective) write_projective(w, p);
  }
  if (state) record_frame_params(*state, fr.t, fr.t2, fr.projective.data());
  w.u32(fr.hole_patch_count);
  chunk("FRAM", fr.frame_index, w.data());
}

void StreamWriter::patch(const HolePatch& p) {
  ByteWriter w;
  w.u32(p.frame_index);
  w.u8(p.tile_log2);
  w.u32(std::uint32_t(p.tiles.size()));
  for (std::size_t i = 0; i < p.tiles.size(); ++i)
    w.leb128(i == 0 ? p.tiles[0] : p.tiles[i] - p.tiles[i - 1] - 1);
  w.u8(p.keyframe_codec);
  w.u32(std::uint32_t(p.payload.size()));
  w.bytes(p.payload);
  chunk("PTCH", p.frame_index, w.data());
  raise_version_minor(kVersionMinorPatches);  // the lowest version with the feature (spec.md 10)
}

void StreamWriter::residual(const FrameResidual& r) {
  ByteWriter w;
  w.u32(r.frame_index);
  w.u32(r.x);
  w.u32(r.y);
  w.u32(r.width);
  w.u32(r.height);
  w.u8(r.residual_codec);
  w.bytes(r.payload);
  chunk("RESD", r.frame_index, w.data());
  raise_version_major(kVersionMajorGeometry);
  raise_version_minor_geometry(kVersionMinorPredictedKeyframes);
}

std::vector<std::uint8_t> StreamWriter::finish() {
  ByteWriter idx;
  idx.u32(std::uint32_t(index_.size()));
  for (const IndexEntry& e : index_) {
    idx.bytes(e.type.data(), 4);
    idx.u32(e.id);
    idx.u64(e.offset);
  }
  const std::uint64_t index_offset = bytes_.size();
  chunk("INDX", 0, idx.data(), false);
  ByteWriter end;
  end.u64(index_offset);
  chunk("SEND", 0, end.data(), false);
  return std::move(bytes_);
}

bool StreamScanner::signature_possible(const std::uint8_t* data, std::size_t size, std::string& error) {
  if (std::memcmp(data, kSignature.data(), std::min(size, kSignature.size())) != 0)
    return error = "not a morph-map stream (bad signature)", false;
  return true;
}

bool StreamScanner::file_header(const std::uint8_t* data, std::string& error) {
  if (!signature_possible(data, kFileHeaderSize, error)) return false;
  if (data[8] != kVersionMajor && data[8] != kVersionMajorGeometry)
    return error = "unsupported stream version " + std::to_string(data[8]) + "." + std::to_string(data[9]) +
                   " (this decoder reads versions 1.x and 2.x)",
           false;
  if (data[10] != 0 || data[11] != 0) return error = "file header: reserved bytes must be zero", false;
  version_major_ = data[8];
  version_minor_ = data[9];
  have_file_header_ = true;
  return true;
}

bool StreamScanner::chunk_header(const std::uint8_t* data, std::uint64_t offset, ChunkRef& c,
                                 std::string& error) {
  ByteReader r(data, 8);
  c.offset = offset;
  c.size = r.u32();
  std::memcpy(c.type.data(), r.take(4), 4);
  c.payload = data + 8;
  if (c.size > kMaxChunkSize)
    return error = type_name(c.type) + " chunk at offset " + std::to_string(offset) + ": size " +
                   std::to_string(c.size) + " exceeds the limit",
           false;
  return true;
}

bool StreamScanner::keeps_payload(const std::array<char, 4>& type) {
  for (const char* t : {"NODE", "FACE", "GEOM", "PTCH", "RESD", "INDX"})
    if (std::memcmp(type.data(), t, 4) == 0) return true;
  return false;
}

bool StreamScanner::add_header(const ChunkRef& c, const std::string& where, std::string& error) {
  if (!type_is(c, "SEQH")) return error = "the first chunk must be SEQH, found " + where, false;
  ByteReader hr(c.payload, c.size);
  if (!read_header_fields(hr, header_, error)) return false;
  // Every frame needs a FRAM chunk of at least kMinFrameChunk bytes: a
  // count the stream cannot hold is rejected before it sizes a table.
  if (limits_.stream_size && std::uint64_t(header_.frame_count) * kMinFrameChunk > limits_.stream_size)
    return error = "stream is truncated or SEQH is wrong: " + std::to_string(header_.frame_count) +
                   " frames cannot fit in " + std::to_string(limits_.stream_size) + " bytes",
           false;
  if (limits_.max_pixels && std::uint64_t(header_.width) * header_.height > limits_.max_pixels)
    return error = "frame size " + std::to_string(header_.width) + "x" + std::to_string(header_.height) +
                   " exceeds the configured pixel limit",
           false;
  // Only now: a header that failed a check must not pass for one (a seek
  // keeps the header).
  have_header_ = true;
  header_end_ = c.offset + 12 + c.size;
  return true;
}

bool StreamScanner::add_frame(const ChunkRef& c, const std::string& where, std::string& error) {
  ByteReader pr(c.payload, c.size);
  FrameRecord f;
  f.frame_index = pr.u32();
  const std::uint32_t type = pr.u8();
  f.ref_id = pr.u32();
  f.t = pr.u32();
  f.t2 = pr.u32();
  const std::uint32_t count_byte = pr.u8();
  const std::uint32_t param_count = count_byte & ~std::uint32_t(kParamsCodedFlag);
  f.params_coded = (count_byte & kParamsCodedFlag) != 0;
  if (param_count > 3) return error = where + ": projective_param_count exceeds 3", false;
  f.projective.resize(param_count);
  const std::uint8_t* coded = nullptr;
  std::uint32_t coded_size = 0;
  if (f.params_coded) {
    if (version_major_ < kVersionMajorGeometry)
      return error = where + ": coded projective params need a version 2 stream", false;
    if (param_count == 0)
      return error = where + ": coded projective params but projective_param_count is 0", false;
    coded_size = pr.u32();
    coded = pr.take(coded_size);
  } else {
    for (ProjectiveParams& p : f.projective)
      if (!read_projective(pr, p)) return error = where + ": projective params out of range", false;
  }
  const std::uint32_t holes = pr.u32();
  if (!pr.ok() || pr.remaining() != 0) return error = where + ": wrong size for a frame record", false;
  const std::string fw = where + " (frame " + std::to_string(f.frame_index) + ")";
  if (f.frame_index >= header_.frame_count) return error = fw + ": frame_index out of range", false;
  if (frames_.contains(f.frame_index)) return error = fw + ": frame appears twice", false;
  if (type > 1) return error = fw + ": unknown frame_type " + std::to_string(type), false;
  f.type = FrameType(type);
  if (holes > (kFramePatched | kFrameResidual))
    return error = fw + ": hole_patch_count must be at most 3", false;
  const bool patched = holes & kFramePatched, has_patch = patches_.contains(f.frame_index);
  if (patched && !has_patch) return error = fw + ": hole_patch_count is 1 but no PTCH precedes it", false;
  if (!patched && has_patch) return error = fw + ": a PTCH precedes it but hole_patch_count is 0", false;
  const bool corrected = holes & kFrameResidual, has_residual = residuals_.contains(f.frame_index);
  if (corrected && !has_residual)
    return error = fw + ": hole_patch_count has bit 1 set but no RESD precedes it", false;
  if (!corrected && has_residual)
    return error = fw + ": a RESD precedes it but bit 1 of hole_patch_count is 0", false;
  if (patched && f.type != FrameType::face) return error = fw + ": a node frame has no hole patch", false;
  if (corrected && f.type != FrameType::face) return error = fw + ": a node frame has no residual", false;
  f.hole_patch_count = holes;
  if (f.type == FrameType::node) {
    if (f.ref_id >= header_.node_count || !nodes_.contains(f.ref_id))
      return error = fw + ": names node " + std::to_string(f.ref_id) + ", which has not been sent", false;
    if (f.t != 0 || f.t2 != 0 || param_count != 0)
      return error = fw + ": a node frame carries no t or params", false;
  } else {
    if (f.ref_id >= header_.face_count || !faces_.contains(f.ref_id))
      return error = fw + ": names face " + std::to_string(f.ref_id) + ", which has not been sent", false;
    if (std::uint64_t(f.t) + f.t2 > 65536u)
      return error = fw + ": t + t2 = " + std::to_string(std::uint64_t(f.t) + f.t2) + " exceeds 65536", false;
    if (param_count > 0 && !frame_params(f, coded, coded_size, fw, error)) return false;
  }
  const std::uint32_t index = f.frame_index;
  frames_.emplace(index, std::move(f));
  return true;
}

bool StreamScanner::frame_params(FrameRecord& f, const std::uint8_t* coded, std::uint32_t coded_size,
                                 const std::string& where, std::string& error) {
  auto it = face_params_.find(f.ref_id);
  if (it == face_params_.end()) {
    const ChunkRef& face = faces_.at(f.ref_id);
    it = face_params_.emplace(f.ref_id, face_param_state(face.payload, face.size)).first;
  }
  FaceParamState& state = it->second;
  const bool fits = state.usable && std::size_t(state.source_count) == f.projective.size();
  if (f.params_coded) {
    if (!fits)
      return error = where + ": coded projective params need a face with endpoint params for each source",
             false;
    std::string why;
    if (!read_coded_params(state, f.t, f.t2, coded, coded_size, f.projective.data(), f.param_shifts, why))
      return error = where + ": coded projective params: " + why, false;
  }
  // A frame whose params do not fit its face is rejected when it is decoded
  // (spec.md 3.7); it is no part of the history.
  if (fits) record_frame_params(state, f.t, f.t2, f.projective.data());
  return true;
}

bool StreamScanner::add_chunk(const std::uint8_t* data, std::uint64_t offset, std::string& error,
                              ChunkRef* accepted) {
  ChunkRef c;
  if (!chunk_header(data, offset, c, error)) return false;
  const std::string where = type_name(c.type) + " chunk at offset " + std::to_string(offset);
  const std::uint32_t stored = ByteReader(data + 8 + c.size, 4).u32();
  if (stored != crc32(data + 4, std::size_t(c.size) + 4))
    return error = where + ": checksum mismatch (the chunk is damaged)", false;
  ++chunk_count_;
  if (have_end_) return error = where + ": data after SEND", false;
  if (accepted) *accepted = c;
  if (!have_header_) return add_header(c, where, error);

  ByteReader pr(c.payload, c.size);
  if (type_is(c, "NODE") || type_is(c, "FACE")) {
    const bool is_node = type_is(c, "NODE");
    const std::uint32_t id = pr.u32();
    auto& table = is_node ? nodes_ : faces_;
    if (!pr.ok() || id >= (is_node ? header_.node_count : header_.face_count))
      return error = where + ": id " + std::to_string(id) + " is outside the header's count", false;
    if (table.contains(id)) return error = where + ": id " + std::to_string(id) + " appears twice", false;
    table.emplace(id, c);
  } else if (type_is(c, "GEOM")) {
    const std::uint32_t id = pr.u32();
    if (version_major_ < kVersionMajorGeometry)
      return error = where + ": node geometry needs a version 2 stream", false;
    if (!pr.ok() || id >= header_.node_count)
      return error = where + ": node_id " + std::to_string(id) + " is outside the header's count", false;
    if (!nodes_.contains(id))
      return error = where + ": comes before the NODE of node " + std::to_string(id), false;
    if (geometries_.contains(id)) return error = where + ": node " + std::to_string(id) + " has two", false;
    geometries_.emplace(id, c);
  } else if (type_is(c, "PTCH") || type_is(c, "RESD")) {
    const bool residual = type_is(c, "RESD");
    if (residual && version_major_ < kVersionMajorGeometry)
      return error = where + ": a frame residual needs a version 2 stream", false;
    // Read before asking whether the read worked.
    const std::uint32_t frame = pr.u32();
    if (!add_correction(c, frame, pr.ok(), where, residual ? residuals_ : patches_, error)) return false;
  } else if (type_is(c, "FRAM")) {
    if (!add_frame(c, where, error)) return false;
  } else if (type_is(c, "INDX")) {
    if (have_index_) return error = where + ": a second INDX", false;
    have_index_ = true;
    index_chunk_ = c;
    return true;
  } else if (type_is(c, "SEND")) {
    index_offset_ = pr.u64();
    if (!pr.ok() || pr.remaining() != 0) return error = where + ": wrong size", false;
    have_end_ = true;
    return true;
  } else if (c.type[0] >= 'A' && c.type[0] <= 'Z') {
    return error = where + ": unknown critical chunk type", false;
  } else {
    return true;  // lowercase first letter: ancillary, skipped
  }
  records_.push_back({c.type, c.offset});
  return true;
}

bool StreamScanner::add_correction(const ChunkRef& c, std::uint32_t frame, bool read,
                                   const std::string& where,
                                   std::unordered_map<std::uint32_t, ChunkRef>& table, std::string& error) {
  if (!read || frame >= header_.frame_count)
    return error = where + ": frame_index " + std::to_string(frame) + " is outside the header's count", false;
  if (frames_.contains(frame))
    return error = where + ": comes after the record of frame " + std::to_string(frame), false;
  if (table.contains(frame)) return error = where + ": frame " + std::to_string(frame) + " has two", false;
  table.emplace(frame, c);
  return true;
}

bool StreamScanner::check_index(std::string& error) const {
  if (index_offset_ != index_chunk_.offset) return error = "SEND does not point at the INDX chunk", false;
  ByteReader ir(index_chunk_.payload, index_chunk_.size);
  const std::uint32_t n = ir.u32();
  if (!ir.ok() || n != records_.size() || ir.remaining() != std::size_t(n) * 16)
    return error = "INDX does not list every record", false;
  for (const RecordPlace& c : records_) {
    const std::uint8_t* t = ir.take(4);
    ir.u32();
    const std::uint64_t off = ir.u64();
    if (std::memcmp(t, c.type.data(), 4) != 0 || off != c.offset)
      return error = "INDX disagrees with the chunk at offset " + std::to_string(c.offset), false;
  }
  return true;
}

bool StreamScanner::finish(const std::uint8_t* rest, std::size_t size, std::uint64_t offset,
                           std::string& error) {
  if (!have_file_header_) return error = "not a morph-map stream (bad signature)", false;
  if (size > 0 && size < 12)
    return error = "stream is truncated inside the chunk at offset " + std::to_string(offset), false;
  if (size > 0) {
    std::array<char, 4> type;
    std::memcpy(type.data(), rest + 4, 4);
    return error = "stream is truncated inside the " + type_name(type) + " chunk at offset " +
                   std::to_string(offset),
           false;
  }
  if (!have_header_) return error = "stream has no SEQH chunk", false;
  if (!have_end_) return error = "stream is truncated: it does not end with a SEND chunk", false;
  if (resumed_) return true;  // the records before the resume point were not seen
  // No duplicates and no index past the count: when fewer than frame_count
  // frames have a record, the first gap is among the first size() + 1.
  for (std::uint32_t i = 0; frames_.size() < header_.frame_count; ++i)
    if (!frames_.contains(i)) return error = "frame " + std::to_string(i) + " has no frame record", false;
  // The index must describe exactly the records found.
  if (have_index_) return check_index(error);
  if (index_offset_ != 0) return error = "SEND points at an INDX chunk that is not there", false;
  return true;
}

void StreamScanner::resume() {
  have_end_ = have_index_ = false;
  resumed_ = true;
  index_offset_ = 0;
  index_chunk_ = ChunkRef{};
  nodes_.clear();
  faces_.clear();
  geometries_.clear();
  patches_.clear();
  residuals_.clear();
  frames_.clear();
  face_params_.clear();
  records_.clear();
}

void StreamScanner::take(StreamMap& map) {
  map = StreamMap{};
  map.header = header_;
  map.nodes.resize(header_.node_count);
  for (const auto& [id, c] : nodes_) map.nodes[id] = c;
  map.faces.resize(header_.face_count);
  for (const auto& [id, c] : faces_) map.faces[id] = c;
  if (!geometries_.empty()) map.geometries.resize(header_.node_count);
  for (const auto& [id, c] : geometries_) map.geometries[id] = c;
  map.frames.resize(header_.frame_count);
  for (auto& [index, f] : frames_) map.frames[index] = std::move(f);
  if (!patches_.empty()) map.patches.resize(header_.frame_count);
  for (const auto& [frame, c] : patches_) map.patches[frame] = c;
  if (!residuals_.empty()) map.residuals.resize(header_.frame_count);
  for (const auto& [frame, c] : residuals_) map.residuals[frame] = c;
  map.chunk_count = chunk_count_;
}

bool scan_stream(const std::uint8_t* data, std::size_t size, StreamMap& map, std::string& error) {
  map = StreamMap{};
  StreamScanner scanner({.stream_size = size});
  std::size_t pos = 0;
  if (size >= kFileHeaderSize) {
    if (!scanner.file_header(data, error)) return false;
    pos = kFileHeaderSize;
    while (size - pos >= 12) {
      ChunkRef c;
      if (!StreamScanner::chunk_header(data + pos, pos, c, error)) return false;
      if (size - pos - 12 < c.size) break;  // truncated inside it: finish() says so
      if (!scanner.add_chunk(data + pos, pos, error)) return false;
      pos += std::size_t(c.size) + 12;
    }
  }
  if (!scanner.finish(data + pos, size - pos, pos, error)) return false;
  scanner.take(map);
  return true;
}

bool read_geometry(const ChunkRef& c, const SequenceHeader& header, NodeGeometry& g, std::string& error) {
  const std::uint32_t id = c.size >= 4 ? ByteReader(c.payload, 4).u32() : 0;
  std::string why;
  if (!read_geometry(c.payload, c.size, header.width, header.height, header.node_count, g, why))
    return error = describe(c, id) + ": " + why, false;
  return true;
}

bool read_node(const ChunkRef& c, Node& n, std::string& error, bool alpha) {
  ByteReader r(c.payload, c.size);
  n.node_id = r.u32();
  const std::string where = describe(c, n.node_id);
  n.frame_index = r.u32();
  n.camera.fx = r.f64();
  n.camera.fy = r.f64();
  n.camera.cx = r.f64();
  n.camera.cy = r.f64();
  for (double& v : n.camera.cam_to_world) v = r.f64();
  n.lattice_col = std::int32_t(r.u32());
  n.lattice_row = std::int32_t(r.u32());
  n.keyframe_codec = std::uint8_t(r.u8());
  const std::uint32_t payload_size = r.u32();
  if (!r.ok() || (alpha ? r.remaining() < payload_size : r.remaining() != payload_size))
    return error = where + ": keyframe payload size is wrong", false;
  if (n.keyframe_codec > kKeyframePredicted)
    return error = where + ": unknown keyframe_codec " + std::to_string(n.keyframe_codec), false;
  const std::uint8_t* p = r.take(payload_size);
  n.payload.assign(p, p + payload_size);
  n.alpha.clear();
  if (alpha) {
    const std::uint32_t alpha_size = r.u32();
    if (!r.ok() || r.remaining() != alpha_size) return error = where + ": alpha mask size is wrong", false;
    const std::uint8_t* a = r.take(alpha_size);
    n.alpha.assign(a, a + alpha_size);
  }
  return true;
}

bool read_frame_residual(const ChunkRef& c, const SequenceHeader& header, FrameResidual& r,
                         std::string& error) {
  ByteReader br(c.payload, c.size);
  r.frame_index = br.u32();
  const std::string where = describe(c, r.frame_index);
  r.x = br.u32();
  r.y = br.u32();
  r.width = br.u32();
  r.height = br.u32();
  r.residual_codec = std::uint8_t(br.u8());
  if (!br.ok()) return error = where + ": residual header is truncated", false;
  if (r.width < 1 || r.height < 1 || std::uint64_t(r.x) + r.width > header.width ||
      std::uint64_t(r.y) + r.height > header.height)
    return error = where + ": region is outside the frame", false;
  if (r.residual_codec > 1)
    return error = where + ": unknown residual codec " + std::to_string(r.residual_codec), false;
  const std::uint8_t* p = br.take(br.remaining());
  r.payload.assign(p, p + (c.size - kResidualHeaderSize));
  return true;
}

bool read_patch(const ChunkRef& c, const SequenceHeader& header, HolePatch& p, std::string& error) {
  ByteReader r(c.payload, c.size);
  p.frame_index = r.u32();
  const std::string where = describe(c, p.frame_index);
  p.tile_log2 = std::uint8_t(r.u8());
  const std::uint32_t count = r.u32();
  if (!r.ok()) return error = where + ": truncated patch header", false;
  if (p.tile_log2 < kMinPatchTileLog2 || p.tile_log2 > kMaxPatchTileLog2)
    return error = where + ": tile_log2 " + std::to_string(p.tile_log2) + " is outside 3..6", false;
  const std::uint64_t total = std::uint64_t(patch_tiles_across(header.width, p.tile_log2)) *
                              patch_tiles_across(header.height, p.tile_log2);
  // Each index takes at least one byte: the count is checked against both
  // the grid and the payload before the table is sized.
  if (count < 1 || count > total || count > r.remaining())
    return error = where + ": tile_count " + std::to_string(count) + " is outside 1.." +
                   std::to_string(std::min<std::uint64_t>(total, r.remaining())),
           false;
  p.tiles.resize(count);
  std::uint64_t next = 0;  // the smallest index the next tile may have
  for (std::uint32_t i = 0; i < count; ++i) {
    const std::uint64_t index = next + r.leb128();
    if (!r.ok() || index >= total)
      return error = where + ": tile " + std::to_string(i) + " (index " + std::to_string(index) +
                     ") is outside the frame's " + std::to_string(total) + " tiles",
             false;
    p.tiles[i] = std::uint32_t(index);
    next = index + 1;
  }
  p.keyframe_codec = std::uint8_t(r.u8());
  const std::uint32_t payload_size = r.u32();
  if (!r.ok() || r.remaining() != payload_size)
    return error = where + ": mosaic payload size is wrong", false;
  if (p.keyframe_codec > 1)
    return error = where + ": unknown keyframe_codec " + std::to_string(p.keyframe_codec), false;
  const std::uint8_t* data = r.take(payload_size);
  p.payload.assign(data, data + payload_size);
  return true;
}

bool read_face(const ChunkRef& c, const SequenceHeader& header, std::uint32_t node_count, Face& f,
               std::string& error) {
  ByteReader r(c.payload, c.size);
  f.face_id = r.u32();
  const std::string where = describe(c, f.face_id);
  f.source_count = std::uint8_t(r.u8());
  if (!r.ok() || f.source_count < 2 || f.source_count > 3)
    return error = where + ": source_count must be 2 or 3", false;
  for (int s = 0; s < f.source_count; ++s) {
    f.node_ids[std::size_t(s)] = r.u32();
    if (r.ok() && f.node_ids[std::size_t(s)] >= node_count)
      return error = where + ": names node " + std::to_string(f.node_ids[std::size_t(s)]) +
                     ", which does not exist",
             false;
  }
  f.motion_model = std::uint8_t(r.u8());
  f.resampling = std::uint8_t(r.u8());
  f.max_block_log2 = std::uint8_t(r.u8());
  if (!r.ok()) return error = where + ": truncated face header", false;
  if (f.motion_model > kMotionModelPlanar)
    return error = where + ": unknown motion_model " + std::to_string(f.motion_model), false;
  if (f.resampling > 1) return error = where + ": unknown resampling " + std::to_string(f.resampling), false;
  if (f.max_block_log2 > kMaxBlockLog2) return error = where + ": max_block_log2 exceeds 8", false;
  if (f.source_count == 3 && !uses_projective_params(f.motion_model))
    return error = where + ": a three-source face must use motion_model 1 or 2", false;
  const bool planar = f.motion_model == kMotionModelPlanar;
  if (planar && f.max_block_log2 != 0)
    return error = where + ": a planar face's max_block_log2 must be 0", false;
  if (uses_projective_params(f.motion_model))
    for (int s = 0; s < f.source_count; ++s)
      for (int j = 0; j < f.source_count; ++j)
        if (!read_projective(r, f.endpoints[std::size_t(s)][std::size_t(j)]))
          return error = where + ": endpoint params missing or out of range", false;
  f.blocks.clear();
  if (planar) {
    if (r.remaining() != 0) return error = where + ": a planar face has data after its endpoints", false;
    return true;  // its blocks come from its nodes' GEOM chunks
  }
  std::string why;
  if (!read_block_list(r.position(), r.remaining(), header.width, header.height, f, why))
    return error = where + ": " + why, false;
  return true;
}

}  // namespace mm::bs
