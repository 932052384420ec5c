// A stream through the decoder's streaming API in pieces (mmdec_send_data,
// mmdec_get_picture), and the same stream through mmdec_open and
// mmdec_decode_frame, so that tests can compare the two exactly.
#pragma once

#include <algorithm>
#include <cerrno>
#include <cstdint>
#include <cstring>
#include <functional>
#include <string>
#include <vector>

#include "chunk_places.h"
#include "mmdec/mmdec.h"

namespace mm::testing {

using Bytes = std::vector<std::uint8_t>;

struct OutPicture {
  std::uint32_t frame_index = 0;
  Bytes rows;  // 3 * width bytes a row (4 * width: RGBA32), no stride padding
  std::int64_t timestamp = 0;
  void* user_data = nullptr;
  bool operator==(const OutPicture&) const = default;
};

inline Bytes rows_of(const MmdecPicture& p) {
  Bytes out;
  for (std::uint32_t y = 0; y < p.height; ++y) {
    const std::uint8_t* row = p.data + std::ptrdiff_t(y) * p.stride;
    out.insert(out.end(), row, row + std::size_t(p.width) * (p.format == MMDEC_PIXEL_RGBA32 ? 4 : 3));
  }
  return out;
}

// The props the feeder attaches to piece k: a timestamp and a tag.
inline std::int64_t piece_timestamp(std::size_t k) {
  return 1000 + std::int64_t(k);
}
inline void* piece_tag(std::size_t k) {
  return reinterpret_cast<void*>(std::uintptr_t(k + 1));
}

enum class Call { none, send, drain, get };

struct Streamed {
  std::vector<OutPicture> pictures;
  Call failed = Call::none;  // the call that failed first
  int code = 0;              // its code; 0 when the stream ended cleanly (ENODATA)
  std::string error;         // mmdec_last_error() then
  std::vector<std::size_t> piece_ends;
};

using PieceSizes = std::function<std::size_t(std::size_t piece)>;

inline MmdecSettings default_settings() {
  MmdecSettings s;
  mmdec_default_settings(&s);
  s.output_alpha = 1;  // streams with alpha: RGBA pictures, as their MD5s are
  return s;
}

// Sends `bytes` in pieces of sizes(0), sizes(1), ... (each from a buffer of
// its own), getting every picture ready after each send, then ends the
// stream and gets the rest. Stops sending at the first failure.
inline Streamed stream_in_pieces(const Bytes& bytes, const PieceSizes& sizes,
                                 const MmdecSettings& settings = default_settings()) {
  Streamed out;
  MmdecContext* c = nullptr;
  if (mmdec_open_stream(&c, &settings) != 0) {
    out.failed = Call::send;
    out.code = MMDEC_ERR(EINVAL);
    return out;
  }
  auto fail = [&](Call call, int code) {
    if (out.failed != Call::none) return;  // the first failure is the one to report
    out.failed = call;
    out.code = code;
    out.error = mmdec_last_error(c);
  };
  // Every picture ready; false after a failure.
  auto get_all = [&]() {
    for (;;) {
      MmdecPicture p;
      const int r = mmdec_get_picture(c, &p);
      if (r == MMDEC_ERR(EAGAIN)) return true;
      if (r == MMDEC_ERR(ENODATA)) return false;
      if (r < 0) return fail(Call::get, r), false;
      out.pictures.push_back({p.frame_index, rows_of(p), p.timestamp, p.user_data});
      mmdec_picture_unref(&p);
    }
  };
  bool going = true;
  for (std::size_t pos = 0, k = 0; going && pos < bytes.size(); ++k) {
    const std::size_t n = std::clamp<std::size_t>(sizes(k), 1, bytes.size() - pos);
    const Bytes piece(bytes.begin() + std::ptrdiff_t(pos), bytes.begin() + std::ptrdiff_t(pos + n));
    MmdecDataProps props;
    std::memset(&props, 0, sizeof props);
    props.timestamp = piece_timestamp(k);
    props.user_data = piece_tag(k);
    int r;
    while ((r = mmdec_send_data(c, piece.data(), piece.size(), &props)) == MMDEC_ERR(EAGAIN))
      if (!get_all()) break;
    if (r < 0 && r != MMDEC_ERR(EAGAIN)) fail(Call::send, r);
    going = r == 0 && get_all();
    pos += n;
    out.piece_ends.push_back(pos);
  }
  if (going) {
    const int r = mmdec_send_data(c, nullptr, 0, nullptr);
    if (r < 0) fail(Call::drain, r);
  }
  // After a failure of the stream, the pictures that were ready still come.
  if (out.failed != Call::get) get_all();
  mmdec_close(&c);
  return out;
}

struct Whole {
  std::vector<OutPicture> pictures;  // frames 0, 1, ... up to the first that fails
  bool open_failed = false;
  std::string error;  // of mmdec_open, or of the first frame that fails
};

inline Whole decode_whole(const Bytes& bytes, const MmdecSettings& settings = default_settings()) {
  Whole out;
  MmdecContext* c = nullptr;
  if (mmdec_open(&c, bytes.data(), bytes.size(), &settings) < 0) {
    out.open_failed = true;
    out.error = c ? mmdec_last_error(c) : "";
    mmdec_close(&c);
    return out;
  }
  MmdecStreamInfo info;
  mmdec_get_info(c, &info);
  for (std::uint32_t i = 0; i < info.frame_count; ++i) {
    MmdecPicture p;
    if (mmdec_decode_frame(c, i, &p) < 0) {
      out.error = mmdec_last_error(c);
      break;
    }
    out.pictures.push_back({i, rows_of(p), 0, nullptr});
    mmdec_picture_unref(&p);
  }
  mmdec_close(&c);
  return out;
}

// The index of the piece that holds the last byte of each frame's FRAM
// chunk, by frame_index (a valid stream).
inline std::vector<std::size_t> fram_pieces(const Bytes& b, const std::vector<std::size_t>& piece_ends) {
  std::vector<std::size_t> out;
  for (const ChunkPlace& c : chunk_places(b)) {
    if (c.type != "FRAM") continue;
    const auto piece = std::upper_bound(piece_ends.begin(), piece_ends.end(), c.end - 1) - piece_ends.begin();
    if (out.size() <= c.id) out.resize(c.id + 1);
    out[c.id] = std::size_t(piece);
  }
  return out;
}

}  // namespace mm::testing
