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
#include <vector>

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
  void frame(const FrameRecord& frame);
  // Goes before the FRAM of its frame, which has hole_patch_count 1. Makes
  // the stream's version_minor at least kVersionMinorPatches.
  void patch(const HolePatch& patch);
  // A NODE, FACE or PTCH record whose payload is already serialised
  // (concatenation copies them from other streams).
  void record(const char* type, std::uint32_t id, const std::vector<std::uint8_t>& payload) {
    chunk(type, id, payload);
  }
  // Appends INDX and SEND and returns the whole stream.
  std::vector<std::uint8_t> finish();

  std::size_t size() const { return bytes_.size(); }
  void raise_version_minor(std::uint8_t minor) { bytes_[9] = std::max(bytes_[9], minor); }

 private:
  void chunk(const char* type, std::uint32_t id, const std::vector<std::uint8_t>& payload,
             bool indexed = true);
  SequenceHeader header_;
  std::vector<std::uint8_t> bytes_;
  std::vector<IndexEntry> index_;
};

// What a decoder knows after scanning a stream: the header, and where each
// node, face and frame record is. Every chunk's CRC has been checked.
struct StreamMap {
  SequenceHeader header;
  std::vector<ChunkRef> nodes;      // by node_id
  std::vector<ChunkRef> faces;      // by face_id
  std::vector<FrameRecord> frames;  // by frame_index, all parsed
  std::vector<ChunkRef> patches;    // by frame_index; empty when the stream has none
  std::size_t chunk_count = 0;
};

// Scans and validates the container and every frame record. On failure
// returns false with an error naming the chunk (type, number, offset).
bool scan_stream(const std::uint8_t* data, std::size_t size, StreamMap& map, std::string& error);

bool read_node(const ChunkRef& chunk, Node& node, std::string& error);
// Parses and checks a PTCH chunk (the mosaic payload is left to the keyframe
// decoder).
bool read_patch(const ChunkRef& chunk, const SequenceHeader& header, HolePatch& patch, std::string& error);
bool read_face(const ChunkRef& chunk, const SequenceHeader& header, std::uint32_t node_count, Face& face,
               std::string& error);

// "FACE #3 at offset 1234", for messages.
std::string describe(const ChunkRef& chunk, std::uint32_t id);

}  // namespace mm::bs
