// The body of the streaming fuzz targets: the stream sent to
// mmdec_send_data in pieces whose sizes come from the input, each piece in
// its own exactly-sized heap buffer freed as soon as the call returns (so
// sanitizers see a read past a piece, or a pointer into one kept), every
// picture taken with mmdec_get_picture, and everything checked against
// mmdec_open + mmdec_decode_frame of the same bytes: the same pictures in
// frame_index order, the same error messages (mmdec.h: validation is the
// same, except the frame_count-against-size check only mmdec_open can make).
//
// Input: a stream, whose last chunk's CRC field (rewritten by the checksum
// repair, so free) gives the parameters; or 4 parameter bytes, then the
// stream. Parameters: bits 0-1 the piece sizes (1 byte; 1..16; 1..4096; a
// mix with whole chunks), bit 2 a flush half way (the stream is then sent
// again from its start), the rest seeds the sizes.
#pragma once

#include <algorithm>
#include <string>
#include <utility>
#include <vector>

#include "fuzz_decode.h"

namespace mm::fuzz {

struct PieceParams {
  int mode = 0;
  bool flush = false;
  std::uint32_t seed = 1;

  static PieceParams read(std::uint32_t v) { return {int(v & 3), (v & 4) != 0, (v >> 3) | 1}; }
};

// The pieces' sizes, from a xorshift generator.
class PieceSizes {
 public:
  explicit PieceSizes(const PieceParams& p) : mode_(p.mode), state_(p.seed) {}
  std::size_t next() {
    state_ ^= state_ << 13;
    state_ ^= state_ >> 17;
    state_ ^= state_ << 5;
    switch (mode_) {
      case 0: return 1;
      case 1: return 1 + state_ % 16;
      case 2: return 1 + state_ % 4096;
      default: return (state_ & 8) ? 1 + state_ % 7 : 1 + state_ % 65536;
    }
  }

 private:
  int mode_;
  std::uint32_t state_;
};

// What mmdec_open and mmdec_decode_frame make of the stream: the first
// kMaxFrames frames up to the first that fails.
struct WholeResult {
  bool opened = false;
  std::string error;  // of mmdec_open, or of the frame that fails
  std::uint32_t frame_count = 0;
  int frame_delay = 0;
  std::uint32_t decoded = 0;  // frames that decoded, 0 .. decoded - 1
  bool frame_failed = false;  // frame `decoded` fails with `error`
  std::uint64_t hash[kMaxFrames] = {};
};

inline WholeResult decode_whole(const std::uint8_t* data, std::size_t size, const MmdecSettings& s) {
  WholeResult w;
  MmdecContext* c = nullptr;
  const int rc = mmdec_open(&c, data, size, &s);
  if (rc < 0 && !documented_error(rc)) fail("undocumented error code from mmdec_open");
  w.opened = rc == 0;
  if (!w.opened) {
    w.error = c ? mmdec_last_error(c) : "";
    mmdec_close(&c);
    return w;
  }
  MmdecStreamInfo info;
  if (mmdec_get_info(c, &info) != 0) fail("mmdec_get_info failed on an open context");
  w.frame_count = info.frame_count;
  w.frame_delay = mmdec_get_frame_delay(c);
  const std::uint32_t frames = info.frame_count < kMaxFrames ? info.frame_count : kMaxFrames;
  for (; w.decoded < frames; ++w.decoded) {
    MmdecPicture p;
    if (mmdec_decode_frame(c, w.decoded, &p) < 0) {
      w.frame_failed = true;
      w.error = mmdec_last_error(c);
      break;
    }
    w.hash[w.decoded] = hash_picture(p);
    mmdec_picture_unref(&p);
  }
  mmdec_close(&c);
  return w;
}

// Where the FRAM chunk of each of the first kMaxFrames frames ends (0: none
// seen), from the framing of a stream mmdec_open accepted.
class FramEnds {
 public:
  FramEnds(const std::uint8_t* data, std::size_t size) {
    for (std::size_t pos = bs::kFileHeaderSize; pos <= size && size - pos >= 12;) {
      const std::uint32_t chunk = le32(data + pos);
      if (size - pos - 12 < chunk) break;
      if (std::memcmp(data + pos + 4, "FRAM", 4) == 0 && chunk >= 4 && le32(data + pos + 8) < kMaxFrames)
        end_[le32(data + pos + 8)] = pos + 12 + chunk;
      pos += 12 + std::size_t(chunk);
    }
  }
  std::size_t end(std::uint32_t frame) const { return end_[frame]; }

 private:
  std::size_t end_[kMaxFrames] = {};
};

class PieceFeeder {
 public:
  PieceFeeder(const std::uint8_t* data, std::size_t size, const MmdecSettings& s, const WholeResult& whole)
      : data_(data), size_(size), whole_(whole), frams_(data, size) {
    if (mmdec_open_stream(&c_, &s) != 0) fail("mmdec_open_stream failed");
  }
  PieceFeeder(const PieceFeeder&) = delete;
  PieceFeeder& operator=(const PieceFeeder&) = delete;
  ~PieceFeeder() { mmdec_close(&c_); }

  void run(const PieceParams& params) {
    PieceSizes sizes(params);
    bool flushed = !params.flush;
    std::int64_t piece = 0;
    for (std::size_t pos = 0; pos < size_ && !stopped_; ++piece) {
      if (!flushed && pos >= size_ / 2) {
        if (mmdec_flush(c_) != 0) fail("mmdec_flush failed");
        flushed = true;
        pos = 0;
        next_frame_ = 0;
        ends_.clear();
      }
      const std::size_t n = std::min(sizes.next(), size_ - pos);
      send(pos, n, piece);
      pos += n;
    }
    if (stopped_) return;
    const int rc = mmdec_send_data(c_, nullptr, 0, nullptr);
    if (rc != 0) stream_failed(rc, "the end of the stream");
    if (rc == 0 && whole_.opened && mmdec_get_frame_delay(c_) != whole_.frame_delay)
      fail("streaming and mmdec_open disagree about the frame delay");
    get_all();
    if (!stopped_) finish();
  }

 private:
  // One piece, from a heap buffer of its own that is freed right after.
  void send(std::size_t pos, std::size_t n, std::int64_t piece) {
    MmdecDataProps props;
    std::memset(&props, 0, sizeof props);
    props.timestamp = piece;
    int rc;
    {
      HeapBytes bytes(data_ + pos, n);
      while ((rc = mmdec_send_data(c_, bytes.data(), n, &props)) == MMDEC_ERR(EAGAIN) && !stopped_) get_all();
    }
    if (stopped_) return;
    if (rc != 0) return stream_failed(rc, "a piece");
    ends_.push_back({pos + n, piece});
    get_all();
  }

  void get_all() {
    while (!stopped_) {
      MmdecPicture p;
      const int rc = mmdec_get_picture(c_, &p);
      if (rc == MMDEC_ERR(EAGAIN) || rc == MMDEC_ERR(ENODATA)) {
        if (p.data || p.ref) fail("mmdec_get_picture left a picture behind");
        if (rc == MMDEC_ERR(ENODATA)) ended_ = true;
        return;
      }
      if (rc < 0) return frame_failed(rc, p);
      picture(p);
      mmdec_picture_unref(&p);
    }
  }

  void picture(const MmdecPicture& p) {
    if (p.frame_index != next_frame_) fail("mmdec_get_picture out of frame_index order");
    // Enough: the whole decode stopped there too.
    if (++next_frame_ == kMaxFrames) stopped_ = true;
    if (!whole_.opened) return;  // nothing to compare it with
    if (p.frame_index >= whole_.decoded) fail("streaming decoded a frame mmdec_decode_frame could not");
    if (hash_picture(p) != whole_.hash[p.frame_index]) fail("streaming decoded a frame differently");
    if (p.stride != std::ptrdiff_t(p.width) * 3 || p.format != MMDEC_PIXEL_RGB24)
      fail("a streamed picture has the wrong layout");
    // The props of the piece holding the last byte of the frame's FRAM.
    const std::size_t end = frams_.end(p.frame_index);
    const auto piece = std::lower_bound(ends_.begin(), ends_.end(), std::make_pair(end, std::int64_t(0)));
    if (end == 0 || piece == ends_.end()) fail("a picture whose FRAM chunk was not sent");
    if (p.timestamp != piece->second) fail("a picture does not carry the props of its FRAM's piece");
  }

  // A failure of the stream, from mmdec_send_data.
  void stream_failed(int rc, const char* where) {
    stopped_ = true;
    if (!documented_error(rc) || rc == MMDEC_ERR(ENOMEM))
      fail("undocumented error code from mmdec_send_data");
    const std::string error = mmdec_last_error(c_);
    if (error.empty()) fail("mmdec_send_data failed without a message");
    if (whole_.opened) {
      std::fprintf(stderr, "fuzz: %s: %s\n", where, error.c_str());
      fail("streaming refused a stream mmdec_open accepts");
    }
    if (!size_dependent(whole_.error) && error != whole_.error) {
      std::fprintf(stderr, "fuzz: mmdec_open: %s\nfuzz: streaming: %s\n", whole_.error.c_str(),
                   error.c_str());
      fail("streaming and mmdec_open give different errors");
    }
  }

  // A failure of mmdec_get_picture: a frame that cannot be decoded.
  void frame_failed(int rc, const MmdecPicture& p) {
    stopped_ = true;
    if (p.data || p.ref) fail("a failed mmdec_get_picture left a picture behind");
    if (rc != MMDEC_ERR(EBADMSG)) fail("undocumented error code from mmdec_get_picture");
    const std::string error = mmdec_last_error(c_);
    if (error.empty()) fail("mmdec_get_picture failed without a message");
    if (!whole_.opened) return;  // a frame before the chunk mmdec_open refuses
    if (!whole_.frame_failed || next_frame_ != whole_.decoded || error != whole_.error) {
      std::fprintf(stderr, "fuzz: frame %u: %s\nfuzz: mmdec_decode_frame: %s\n", next_frame_, error.c_str(),
                   whole_.error.c_str());
      fail("streaming fails a frame differently from mmdec_decode_frame");
    }
  }

  // The stream was sent whole and ended; every frame has come out.
  void finish() {
    if (!ended_) fail("no end of stream after the end was sent");
    if (!whole_.opened) {
      std::fprintf(stderr, "fuzz: mmdec_open: %s\n", whole_.error.c_str());
      fail("streaming accepted a stream mmdec_open refuses");
    }
    if (whole_.frame_failed) fail("streaming decoded a frame mmdec_decode_frame could not");
    if (next_frame_ != whole_.frame_count) fail("streaming lost frames");
  }

  // mmdec_open's one check that needs the stream's size.
  static bool size_dependent(const std::string& error) {
    return error.rfind("stream is truncated or SEQH is wrong:", 0) == 0;
  }

  const std::uint8_t* data_;
  std::size_t size_;
  const WholeResult& whole_;
  const FramEnds frams_;
  MmdecContext* c_ = nullptr;
  std::uint32_t next_frame_ = 0;
  bool stopped_ = false, ended_ = false;
  std::vector<std::pair<std::size_t, std::int64_t>> ends_;  // each piece's end and number, in order
};

inline void fuzz_pieces(const std::uint8_t* data, std::size_t size, int n_threads) {
  std::uint32_t param = 0;
  if (!has_signature(data, size)) {
    if (size < 4) return;
    param = le32(data);
    data += 4;
    size -= 4;
  }
  HeapBytes copy(data, size);
  const std::uint32_t crc = repair_checksums(copy.data(), copy.size());
  if (has_signature(data, size)) param = crc;
  MmdecSettings s;
  mmdec_default_settings(&s);
  s.max_pixels = kMaxPixels;
  const WholeResult whole = decode_whole(copy.data(), copy.size(), s);
  s.n_threads = n_threads;
  PieceFeeder feeder(copy.data(), copy.size(), s, whole);
  feeder.run(PieceParams::read(param));
}

}  // namespace mm::fuzz
