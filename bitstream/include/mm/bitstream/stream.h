// The stream container (spec.md 3.2-3.8): a signature, then chunks of
// { u32 size, 4-byte type, payload, u32 CRC-32 of type and payload }.
// SEQH comes first; NODE, FACE and FRAM chunks follow in decoding order (each
// record after the ones it references); INDX lists where every record is;
// SEND closes the stream and points at INDX.
#pragma once

#include <algorithm>
#include <array>
#include <cstdint>
#include <string>
#include <unordered_map>
#include <vector>

#include "mm/bitstream/frame_params.h"
#include "mm/bitstream/node_geometry.h"
#include "mm/bitstream/syntax.h"

namespace mm::bs {

inline constexpr std::array<std::uint8_t, 8> kSignature = {0x8A, 'M', 'M', 'V', 0x0D, 0x0A, 0x1A, 0x0A};
inline constexpr std::size_t kFileHeaderSize = 12;  // signature, version major, minor, 2 reserved bytes

struct ChunkRef {
  std::array<char, 4> type{};
  std::uint64_t offset = 0;  // of the chunk's first byte in the stream
  const std::uint8_t* payload = nullptr;
  std::uint32_t size = 0;
};

class StreamWriter {
 public:
  explicit StreamWriter(const SequenceHeader& header);
  void node(const Node& node);
  void face(const Face& face, int zstd_level = 19);
  // A node's geometry (after its NODE); makes the stream version 2.0.
  void geometry(const NodeGeometry& geometry);
  void frame(const FrameRecord& frame);
  // Goes before the FRAM of its frame, which has hole_patch_count 1. Makes
  // the stream's version_minor at least kVersionMinorPatches.
  void patch(const HolePatch& patch);
  // Goes before the FRAM of its frame, which has kFrameResidual set. Makes
  // the stream version 2.2.
  void residual(const FrameResidual& residual);
  // A NODE, FACE or PTCH record whose payload is already serialised
  // (concatenation copies them from other streams).
  void record(const char* type, std::uint32_t id, const std::vector<std::uint8_t>& payload);
  // Appends INDX and SEND and returns the whole stream.
  std::vector<std::uint8_t> finish();

  std::size_t size() const { return bytes_.size(); }
  // Version 1.x streams name the lowest minor version whose features they
  // use; version 2.0 includes all of 1.2.
  void raise_version_minor(std::uint8_t minor) {
    if (bytes_[8] == kVersionMajor) bytes_[9] = std::max(bytes_[9], minor);
  }
  void raise_version_minor_geometry(std::uint8_t minor) {
    if (bytes_[8] == kVersionMajorGeometry) bytes_[9] = std::max(bytes_[9], minor);
  }
  void raise_version_major(std::uint8_t major) {
    if (bytes_[8] < major) bytes_[8] = major, bytes_[9] = 0;
  }

 private:
  void chunk(const char* type, std::uint32_t id, const std::vector<std::uint8_t>& payload,
             bool indexed = true);
  SequenceHeader header_;
  std::vector<std::uint8_t> bytes_;
  std::vector<IndexEntry> index_;
  // What coding each face's frame params depends on (spec.md 4.10.1).
  std::unordered_map<std::uint32_t, FaceParamState> face_params_;
};

// What a decoder knows after scanning a stream: the header, and where each
// node, face and frame record is. Every chunk's CRC has been checked.
struct StreamMap {
  SequenceHeader header;
  std::vector<ChunkRef> nodes;       // by node_id
  std::vector<ChunkRef> faces;       // by face_id
  std::vector<ChunkRef> geometries;  // by node_id; empty when the stream has none
  std::vector<FrameRecord> frames;   // by frame_index, all parsed
  std::vector<ChunkRef> patches;     // by frame_index; empty when the stream has none
  std::vector<ChunkRef> residuals;   // by frame_index; empty when the stream has none
  std::size_t chunk_count = 0;
};

// The container parsing process (spec.md 3.9) fed one chunk at a time, so
// that a stream can be validated as it arrives (the decoder's streaming input)
// with exactly the checks, in the order and with the messages, that
// scan_stream() applies to a whole stream. A driver calls file_header() on the
// first 12 bytes, then for each chunk chunk_header() on its first 12 bytes and
// add_chunk() once the whole chunk is there, and finish() at the end of the
// stream. Every error is final: a driver stops at the first.
//
// The tables grow only as records arrive, never from the header's counts (a
// header may claim 2^24 frames in 61 bytes). Only a driver that knows the
// stream's size can reject such a header at once (Limits::stream_size).
class StreamScanner {
 public:
  struct Limits {
    // The whole stream's size, when known: SEQH's frame_count is then checked
    // against it (spec.md 3.4: 33 bytes per frame). 0: unknown.
    std::uint64_t stream_size = 0;
    // Frames of more pixels are refused as soon as SEQH is read, before a
    // decoder allocates any picture. 0: only the limits of spec.md 6.
    std::uint64_t max_pixels = 0;
  };
  struct RecordPlace {
    std::array<char, 4> type{};
    std::uint64_t offset = 0;
  };

  StreamScanner() = default;
  explicit StreamScanner(Limits limits) : limits_(limits) {}

  // False once the first `size` bytes of a stream (any number) cannot begin
  // one: its signature is wrong.
  static bool signature_possible(const std::uint8_t* data, std::size_t size, std::string& error);
  // The 12-byte file header.
  bool file_header(const std::uint8_t* data, std::string& error);
  // The size and type of the chunk at `offset`, from its first 12 bytes; false
  // if its size exceeds the limit.
  static bool chunk_header(const std::uint8_t* data, std::uint64_t offset, ChunkRef& chunk,
                           std::string& error);
  // The whole chunk at `offset` (12 + its size bytes): its CRC, its place in
  // the stream, its record. `accepted`, if given, receives the chunk. The
  // scanner keeps pointing into the chunks keeps_payload() names: their bytes
  // must stay where they are while the scanner (or its map) is used.
  bool add_chunk(const std::uint8_t* data, std::uint64_t offset, std::string& error,
                 ChunkRef* accepted = nullptr);
  static bool keeps_payload(const std::array<char, 4>& type);
  // The end of the stream: `rest` holds the `size` bytes after the last whole
  // chunk, at `offset` (all the bytes before the file header was complete).
  bool finish(const std::uint8_t* rest, std::size_t size, std::uint64_t offset, std::string& error);
  // For a stream resumed at a chunk boundary after SEQH (a seek): forgets
  // every record and the index; the checks of finish() that need the whole
  // stream (every frame has a record, INDX lists every record) are skipped.
  void resume();

  bool has_header() const { return have_header_; }
  const SequenceHeader& header() const { return header_; }
  int version_major() const { return version_major_; }
  int version_minor() const { return version_minor_; }
  std::uint64_t header_end() const { return header_end_; }  // offset just past SEQH
  bool resumed() const { return resumed_; }
  // A record, or null while the stream has not carried it.
  const ChunkRef* node(std::uint32_t id) const { return find(nodes_, id); }
  const ChunkRef* face(std::uint32_t id) const { return find(faces_, id); }
  const ChunkRef* geometry(std::uint32_t node_id) const { return find(geometries_, node_id); }
  const ChunkRef* patch(std::uint32_t frame_index) const { return find(patches_, frame_index); }
  const ChunkRef* residual(std::uint32_t frame_index) const { return find(residuals_, frame_index); }
  const FrameRecord* frame(std::uint32_t frame_index) const { return find(frames_, frame_index); }
  // The tables as scan_stream() returns them (moves the frame records out).
  void take(StreamMap& map);

 private:
  template <class T>
  static const T* find(const std::unordered_map<std::uint32_t, T>& table, std::uint32_t id) {
    const auto it = table.find(id);
    return it == table.end() ? nullptr : &it->second;
  }
  bool add_header(const ChunkRef& c, const std::string& where, std::string& error);
  bool add_frame(const ChunkRef& c, const std::string& where, std::string& error);
  // A PTCH or RESD chunk of `frame` (`read`: its frame_index was there),
  // before that frame's record and the only one of its kind.
  bool add_correction(const ChunkRef& c, std::uint32_t frame, bool read, const std::string& where,
                      std::unordered_map<std::uint32_t, ChunkRef>& table, std::string& error);
  // Decodes a face frame's coded params and adds the frame to its face's
  // param history.
  bool frame_params(FrameRecord& f, const std::uint8_t* coded, std::uint32_t coded_size,
                    const std::string& where, std::string& error);
  bool check_index(std::string& error) const;

  Limits limits_;
  bool have_file_header_ = false, have_header_ = false, have_end_ = false, have_index_ = false;
  bool resumed_ = false;
  int version_major_ = 1, version_minor_ = 0;
  SequenceHeader header_;
  std::uint64_t header_end_ = 0, index_offset_ = 0;
  ChunkRef index_chunk_;
  std::unordered_map<std::uint32_t, ChunkRef> nodes_, faces_, geometries_, patches_, residuals_;
  std::unordered_map<std::uint32_t, FrameRecord> frames_;
  // Per face, once a frame of it carries params (spec.md 4.10.1).
  std::unordered_map<std::uint32_t, FaceParamState> face_params_;
  std::vector<RecordPlace> records_;  // NODE, FACE, FRAM and PTCH chunks in stream order
  std::size_t chunk_count_ = 0;
};

// Scans and validates the container and every frame record (a StreamScanner
// over the whole stream). On failure returns false with an error naming the
// chunk (type, number, offset).
bool scan_stream(const std::uint8_t* data, std::size_t size, StreamMap& map, std::string& error);

// `alpha`: the stream's sequence header has kSeqFlagAlpha (the node then
// carries an alpha mask after its keyframe payload).
bool read_node(const ChunkRef& chunk, Node& node, std::string& error, bool alpha = false);
bool read_geometry(const ChunkRef& chunk, const SequenceHeader& header, NodeGeometry& geometry,
                   std::string& error);
// Parses and checks a PTCH chunk (the mosaic payload is left to the keyframe
// decoder).
bool read_patch(const ChunkRef& chunk, const SequenceHeader& header, HolePatch& patch, std::string& error);
// Parses and checks a RESD chunk's fixed part (spec.md 5.9; the residual
// payload is left to the keyframe decoder).
bool read_frame_residual(const ChunkRef& chunk, const SequenceHeader& header, FrameResidual& residual,
                         std::string& error);
bool read_face(const ChunkRef& chunk, const SequenceHeader& header, std::uint32_t node_count, Face& face,
               std::string& error);

// "FACE #3 at offset 1234", for messages.
std::string describe(const ChunkRef& chunk, std::uint32_t id);

}  // namespace mm::bs
