// libFuzzer target: frame residuals (RESD chunks, bitstream 2.2, spec.md
// 3.7.2 and 5.9). The chunk parser, mm::bs::read_frame_residual, on
// arbitrary payloads against a small fixed sequence header; what it accepts
// must be what it read (the region inside the frame, computed without
// overflow; codec 0 or 1; the payload the rest of the chunk) and write back
// to the same bytes (StreamWriter::residual). The residual is then added to
// a fixed patterned frame (core::add_frame_residual, with one thread and
// two, which must agree): the result must be the frame plus the residual
// decoded alone inside the region (mod 256, or offset by 128 and clamped)
// and the frame itself outside, or a failure with a "residual: " message
// that leaves the frame alone.
//
// Input: 3 parameter bytes (width - 1 and height - 1, each taken modulo 64;
// flags: bit 0 plain), then the RESD payload; plain: its first 21 bytes as
// they are, then the residual's content (a lossless residual's planes),
// which the harness puts into a zstd frame. A stream (it starts with the
// signature; its checksums are repaired) gives its RESD chunks at its frame
// size (up to 64 x 64).
#include <algorithm>
#include <cstring>
#include <string>
#include <vector>

#include "fuzz_util.h"
#include "mm/core/keyframe_decoder.h"
#include "mm/core/predicted_keyframe.h"

namespace {

[[noreturn]] void fail(const char* what) {
  std::fprintf(stderr, "fuzz: %s\n", what);
  std::abort();
}

constexpr std::size_t kParamBytes = 3;
constexpr std::uint32_t kMaxSide = 64;

bool starts_with(const std::string& s, const std::string& prefix) {
  return s.rfind(prefix, 0) == 0;
}
bool ends_with(const std::string& s, const std::string& suffix) {
  return s.size() >= suffix.size() && s.compare(s.size() - suffix.size(), suffix.size(), suffix) == 0;
}

mm::RgbImage pattern(int width, int height) {
  mm::RgbImage img{width, height};
  for (std::size_t i = 0; i < img.pixels.size(); ++i) img.pixels[i] = std::uint8_t((i * 2654435761u) >> 13);
  return img;
}

mm::bs::SequenceHeader header_of(std::uint32_t width, std::uint32_t height) {
  mm::bs::SequenceHeader h;
  h.width = width;
  h.height = height;
  h.frame_count = 4;
  h.node_count = 1;
  h.face_count = 1;
  return h;
}

// The RESD payload StreamWriter::residual writes for `r`.
std::vector<std::uint8_t> written(const mm::bs::SequenceHeader& h, const mm::bs::FrameResidual& r) {
  mm::bs::StreamWriter w(h);
  w.residual(r);
  const std::vector<std::uint8_t> b = w.finish();
  for (std::size_t pos = mm::bs::kFileHeaderSize; pos + 12 <= b.size();) {
    const std::uint32_t size = mm::fuzz::le32(b.data() + pos);
    if (std::memcmp(b.data() + pos + 4, "RESD", 4) == 0)
      return std::vector<std::uint8_t>(b.data() + pos + 8, b.data() + pos + 8 + size);
    pos += 12 + std::size_t(size);
  }
  fail("StreamWriter::residual wrote no RESD chunk");
}

void exercise(const std::uint8_t* data, std::size_t size, const mm::bs::SequenceHeader& h) {
  const mm::fuzz::HeapBytes payload(data, size);
  mm::bs::ChunkRef c;
  std::memcpy(c.type.data(), "RESD", 4);
  c.offset = 1234;
  c.payload = payload.data();
  c.size = std::uint32_t(size);
  mm::bs::FrameResidual r;
  std::string error;
  if (!mm::bs::read_frame_residual(c, h, r, error)) {
    if (!starts_with(error, "RESD #") || !(ends_with(error, ": residual header is truncated") ||
                                           ends_with(error, ": region is outside the frame") ||
                                           error.find(": unknown residual codec ") != std::string::npos))
      fail("read_frame_residual failed without one of its messages");
    if ((size < mm::bs::kResidualHeaderSize) != ends_with(error, "truncated"))
      fail("read_frame_residual: truncated or not");
    return;
  }
  if (size < mm::bs::kResidualHeaderSize || r.frame_index != mm::fuzz::le32(payload.data()) ||
      r.x != mm::fuzz::le32(payload.data() + 4) || r.y != mm::fuzz::le32(payload.data() + 8) ||
      r.width != mm::fuzz::le32(payload.data() + 12) || r.height != mm::fuzz::le32(payload.data() + 16) ||
      r.residual_codec != payload.data()[20] || r.residual_codec > 1 || r.width < 1 || r.height < 1 ||
      std::uint64_t(r.x) + r.width > h.width || std::uint64_t(r.y) + r.height > h.height ||
      r.payload.size() != size - mm::bs::kResidualHeaderSize ||
      !std::equal(r.payload.begin(), r.payload.end(), payload.data() + mm::bs::kResidualHeaderSize))
    fail("read_frame_residual accepted what it should not, or misread it");
  const std::vector<std::uint8_t> again = written(h, r);
  if (again.size() != size || std::memcmp(again.data(), payload.data(), size) != 0)
    fail("StreamWriter::residual does not give the payload back");

  const int w = int(h.width), ht = int(h.height);
  const mm::RgbImage before = pattern(w, ht);
  mm::RgbImage out = before, threaded = before;
  const bool added = mm::core::add_frame_residual(r, out, error);
  std::string threaded_error;
  if (mm::core::add_frame_residual(r, threaded, threaded_error, 2) != added ||
      threaded.pixels != out.pixels || threaded_error != (added ? std::string() : error))
    fail("add_frame_residual depends on its threads");
  if (out.width != w || out.height != ht || out.pixels.size() != before.pixels.size())
    fail("add_frame_residual changed the frame's size");
  if (!added) {
    if (!starts_with(error, "residual: ")) fail("add_frame_residual failed without its prefix");
    if (out.pixels != before.pixels) fail("add_frame_residual changed the frame on failure");
    return;
  }
  mm::RgbImage d;
  if (!mm::core::decode_keyframe(r.residual_codec, r.payload.data(), r.payload.size(), int(r.width),
                                 int(r.height), d, error))
    fail("a residual that adds does not decode alone");
  for (int y = 0; y < ht; ++y)
    for (int x = 0; x < w; ++x) {
      const bool inside = std::uint32_t(x) >= r.x && std::uint32_t(x) < r.x + r.width &&
                          std::uint32_t(y) >= r.y && std::uint32_t(y) < r.y + r.height;
      for (int k = 0; k < 3; ++k) {
        const int p = before.at(x, y)[k];
        int want = p;
        if (inside) {
          const int s = d.at(x - int(r.x), y - int(r.y))[k];
          want = r.residual_codec == mm::core::kKeyframeLossless ? (p + s) & 255
                                                                 : std::clamp(p + s - 128, 0, 255);
        }
        if (out.at(x, y)[k] != want)
          fail("the frame is not its picture plus the residual in the region only");
      }
    }
}

// Stream mode: every RESD chunk at the stream's frame size.
void stream(const std::uint8_t* data, std::size_t size) {
  const mm::fuzz::HeapBytes copy(data, size);
  mm::fuzz::repair_checksums(copy.data(), copy.size());
  mm::bs::StreamMap map;
  std::string error;
  if (!mm::bs::scan_stream(copy.data(), copy.size(), map, error)) return;
  if (map.header.width > kMaxSide || map.header.height > kMaxSide) return;
  for (const mm::bs::ChunkRef& c : map.residuals)
    if (c.payload) exercise(c.payload, c.size, map.header);
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (mm::fuzz::has_signature(data, size)) {
    stream(data, size);
    return 0;
  }
  if (size < kParamBytes) return 0;
  const mm::bs::SequenceHeader h = header_of(1 + data[0] % kMaxSide, 1 + data[1] % kMaxSide);
  const bool plain = (data[2] & 1) != 0;
  data += kParamBytes;
  size -= kParamBytes;
  if (plain && size >= mm::bs::kResidualHeaderSize) {
    std::vector<std::uint8_t> payload(data, data + mm::bs::kResidualHeaderSize);
    const std::vector<std::uint8_t> frame =
        mm::fuzz::zstd_frame(data + mm::bs::kResidualHeaderSize, size - mm::bs::kResidualHeaderSize);
    payload.insert(payload.end(), frame.begin(), frame.end());
    exercise(payload.data(), payload.size(), h);
  } else {
    exercise(data, size, h);
  }
  return 0;
}
