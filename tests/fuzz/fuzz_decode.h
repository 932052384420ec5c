// The body of the mmdec fuzz targets: the input as a whole stream in its own
// exactly-sized heap buffer (freed as soon as mmdec_open, which copies it,
// returns), up to kMaxFrames frames decoded, a view of face 0 synthesised at
// a t from the input, and every result checked against the API's promises.
#pragma once

#include <cerrno>
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>

#include "fuzz_util.h"
#include "mmdec/mmdec.h"

namespace mm::fuzz {

inline constexpr std::uint32_t kMaxFrames = 64;

// Each call's return code and a hash of its picture, in fixed arrays so
// that recording them allocates nothing (fuzz_decoder_alloc_fail counts
// allocations, and compares two decodes).
struct Outcome {
  // Frames, one past the end, the synthesised views (at t; at t, t2; of a camera).
  static constexpr int kCalls = kMaxFrames + 4;
  int open_rc = 0;
  int count = 0;
  int rc[kCalls] = {};
  std::uint64_t hash[kCalls] = {};
};

// Called before a target aborts (fuzz_decoder_alloc_fail stops failing
// allocations, so that libFuzzer can save the input).
inline void (*before_abort)() = nullptr;

[[noreturn]] inline void fail(const char* what) {
  if (before_abort) before_abort();
  std::fprintf(stderr, "fuzz: %s\n", what);
  std::abort();
}

inline bool documented_error(int rc) {
  return rc == MMDEC_ERR(EINVAL) || rc == MMDEC_ERR(ENOMEM) || rc == MMDEC_ERR(EBADMSG);
}

inline std::uint64_t hash_picture(const MmdecPicture& p) {
  std::uint64_t h = 14695981039346656037ull;  // FNV-1a
  for (std::uint32_t y = 0; y < p.height; ++y) {
    const std::uint8_t* row = p.data + std::ptrdiff_t(y) * p.stride;
    for (std::size_t i = 0; i < std::size_t(p.width) * 3; ++i) h = (h ^ row[i]) * 1099511628211ull;
  }
  return h;
}

// Checks one decode call's result, records it and releases the picture.
inline void record(Outcome& out, MmdecContext* c, int rc, MmdecPicture& p, const MmdecStreamInfo& info) {
  if (rc == 0) {
    if (!p.data || !p.ref || p.width != info.width || p.height != info.height ||
        p.stride != std::ptrdiff_t(p.width) * 3 || p.format != MMDEC_PIXEL_RGB24)
      fail("a decoded picture does not match the stream info");
    out.hash[out.count] = hash_picture(p);
  } else {
    if (!documented_error(rc)) fail("undocumented error code");
    if (p.data || p.ref) fail("a failed call left a picture behind");
    // ENOMEM and EINVAL need not explain themselves; a bad stream must.
    if (rc == MMDEC_ERR(EBADMSG) && std::strlen(mmdec_last_error(c)) == 0)
      fail("a failed call left no error message");
  }
  out.rc[out.count++] = rc;
  mmdec_picture_unref(&p);
}

inline Outcome decode_all(const std::uint8_t* data, std::size_t size, int n_threads) {
  Outcome out;
  // malloc, not new: the copy is the harness's, not an allocation to fail.
  auto* copy = static_cast<std::uint8_t*>(std::malloc(size ? size : 1));
  if (!copy) fail("out of memory copying the input");
  if (size) std::memcpy(copy, data, size);
  // t: the last chunk's CRC field as the input had it (the repair makes any
  // value valid); kTOne + 1 is out of range, which mmdec_synthesize rejects.
  const std::uint32_t t = repair_checksums(copy, size) % (bs::kTOne + 2);

  MmdecSettings s;
  mmdec_default_settings(&s);
  s.n_threads = n_threads;
  s.max_pixels = kMaxPixels;
  MmdecContext* c = nullptr;
  out.open_rc = mmdec_open(&c, copy, size, &s);
  std::free(copy);  // the context holds its own copy: a pointer into this one would be use-after-free
  if (out.open_rc < 0 && !documented_error(out.open_rc)) fail("undocumented error code from mmdec_open");
  if (out.open_rc == 0) {
    MmdecStreamInfo info;
    if (mmdec_get_info(c, &info) != 0) fail("mmdec_get_info failed on an open context");
    const std::uint32_t frames = info.frame_count < kMaxFrames ? info.frame_count : kMaxFrames;
    for (std::uint32_t i = 0; i <= frames; ++i) {
      // i == frames asks for the frame past the end, which must fail.
      const std::uint32_t index = i < frames ? i : info.frame_count;
      MmdecFrameInfo fi;
      if ((mmdec_get_frame_info(c, index, &fi) == 0) != (i < frames)) fail("mmdec_get_frame_info disagrees");
      MmdecPicture p;
      const int rc = mmdec_decode_frame(c, index, &p);
      if (i == frames && rc == 0) fail("a frame past the end decoded");
      record(out, c, rc, p, info);
    }
    MmdecPicture p;
    const int rc = mmdec_synthesize(c, 0, t, &p);
    if (t > bs::kTOne && rc == 0) fail("mmdec_synthesize accepted t > 65536");
    record(out, c, rc, p, info);
    // Inside a triangle (t2 != 0 must fail on an arc), and a camera the
    // stream's nodes serve (its node and face summaries parsed from the
    // chunks), off centre by an amount the input chooses.
    const int rc_at = mmdec_synthesize_at(c, 0, t / 2, t / 3, &p);
    if (t / 2 + t / 3 > bs::kTOne && rc_at == 0) fail("mmdec_synthesize_at accepted t + t2 > 65536");
    record(out, c, rc_at, p, info);
    MmdecCamera cam{double(info.width), double(info.width), 0.5 * info.width, 0.5 * info.height, {}};
    cam.cam_to_world[0] = cam.cam_to_world[5] = cam.cam_to_world[10] = 1;
    cam.cam_to_world[3] = double(int(t % 201) - 100) / 50;
    cam.cam_to_world[11] = double(int(t / 201 % 101) - 50) / 25;
    record(out, c, mmdec_synthesize_camera(c, &cam, &p, nullptr), p, info);
  }
  mmdec_close(&c);
  if (c) fail("mmdec_close did not clear the context");
  return out;
}

}  // namespace mm::fuzz
