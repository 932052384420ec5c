#include "mm/core/keyframe_decoder.h"

#include <dav1d/dav1d.h>
#include <zstd.h>

#include <algorithm>
#include <cerrno>
#include <cstdarg>
#include <cstdio>
#include <cstring>
#include <vector>

namespace mm::core {
namespace {

// AV1 limits (AV1 spec 5.5.1: frame_width_minus_1 has at most 16 bits).
constexpr int kAv1MaxDimension = 65536;

// AV1 OBU types (AV1 spec 6.2.2).
constexpr unsigned kObuSequenceHeader = 1, kObuTemporalDelimiter = 2, kObuFrameHeader = 3, kObuTileGroup = 4,
                   kObuFrame = 6;

std::string size_text(int width, int height) {
  return std::to_string(width) + "x" + std::to_string(height);
}

bool fail(std::string& error, std::string message) {
  error = std::move(message);
  return false;
}

// ---------------------------------------------------------------- codec 0

// Turns the three residual planes into the sample planes in place (MED only
// looks at samples already reconstructed), then undoes the colour transform
// into `out`.
void reconstruct_in_place(std::uint8_t* planes, int width, int height, RgbImage& out) {
  const std::size_t w = std::size_t(width), h = std::size_t(height), n = w * h;
  for (std::size_t k = 0; k < 3; ++k) {
    std::uint8_t* plane = planes + k * n;
    // med_predict() with its edge cases taken out of the inner loop.
    for (std::size_t i = 1; i < w; ++i) plane[i] = static_cast<std::uint8_t>(plane[i] + plane[i - 1]);
    for (std::size_t j = 1; j < h; ++j) {
      std::uint8_t* row = plane + j * w;
      const std::uint8_t* above = row - w;
      row[0] = static_cast<std::uint8_t>(row[0] + above[0]);
      for (std::size_t i = 1; i < w; ++i)
        row[i] = static_cast<std::uint8_t>(row[i] + med(row[i - 1], above[i], above[i - 1]));
    }
  }
  out.width = width;
  out.height = height;
  out.pixels.resize(n * 3);
  const std::uint8_t *g = planes, *r = g + n, *b = r + n;
  std::uint8_t* dst = out.pixels.data();
  for (std::size_t p = 0; p < n; ++p) {
    dst[3 * p] = static_cast<std::uint8_t>(r[p] + g[p]);
    dst[3 * p + 1] = g[p];
    dst[3 * p + 2] = static_cast<std::uint8_t>(b[p] + g[p]);
  }
}

bool decode_lossless(const std::uint8_t* data, std::size_t size, int width, int height, RgbImage& out,
                     std::string& error) {
  const std::size_t expected = std::size_t(width) * std::size_t(height) * 3;
  if (size == 0 || data == nullptr) return fail(error, "lossless keyframe: empty payload");
  // ZSTD_getFrameContentSize reads the frame header only, so nothing is
  // allocated before the declared size is known to be the right one.
  const unsigned long long declared = ZSTD_getFrameContentSize(data, size);
  if (declared == ZSTD_CONTENTSIZE_ERROR)
    return fail(error, "lossless keyframe: payload does not start with a valid zstd frame header");
  if (declared == ZSTD_CONTENTSIZE_UNKNOWN)
    return fail(error, "lossless keyframe: zstd frame does not declare its content size");
  if (declared != expected)
    return fail(error, "lossless keyframe: zstd frame declares " + std::to_string(declared) +
                           " bytes, expected " + std::to_string(expected) + " (" + size_text(width, height) +
                           " x 3)");
  // A skippable frame would declare 0 bytes, never `expected` (> 0); check
  // the magic anyway so only a real zstd frame is accepted.
  if (size < 4 || data[0] != 0x28 || data[1] != 0xB5 || data[2] != 0x2F || data[3] != 0xFD)
    return fail(error, "lossless keyframe: payload is not a zstd frame (bad magic number)");
  const std::size_t frame_size = ZSTD_findFrameCompressedSize(data, size);
  if (ZSTD_isError(frame_size))
    return fail(error, std::string("lossless keyframe: malformed or truncated zstd frame (") +
                           ZSTD_getErrorName(frame_size) + ")");
  if (frame_size != size)
    return fail(error, "lossless keyframe: zstd frame is " + std::to_string(frame_size) +
                           " bytes but the payload is " + std::to_string(size) +
                           " (exactly one frame expected)");

  std::vector<std::uint8_t> residuals(expected);
  const std::size_t got = ZSTD_decompress(residuals.data(), residuals.size(), data, size);
  if (ZSTD_isError(got))
    return fail(error,
                std::string("lossless keyframe: zstd decompression failed (") + ZSTD_getErrorName(got) + ")");
  if (got != expected)
    return fail(error, "lossless keyframe: zstd frame decompressed to " + std::to_string(got) +
                           " bytes, expected " + std::to_string(expected));
  reconstruct_in_place(residuals.data(), width, height, out);
  return true;
}

// ---------------------------------------------------------------- codec 1

// Checks the OBU layout the spec allows: temporal delimiter (empty), one
// sequence header, then one OBU_FRAME or one OBU_FRAME_HEADER followed by one
// or more OBU_TILE_GROUPs; every OBU with obu_has_size_field = 1 and no
// extension header, the last one ending exactly at the end of the payload.
bool check_obus(const std::uint8_t* data, std::size_t size, std::string& error) {
  enum Expect { kTemporalDelimiter, kSequenceHeader, kFrame, kFirstTileGroup, kTileGroupOrEnd, kEnd };
  static const char* const kWanted[] = {"an empty temporal delimiter", "a sequence header",
                                        "a frame or a frame header",   "a tile group",
                                        "a tile group or the end",     "the end of the payload"};
  Expect expect = kTemporalDelimiter;
  std::size_t pos = 0;
  int index = 0;
  while (pos < size) {
    const std::size_t obu_start = pos;
    const std::uint8_t header = data[pos++];
    const unsigned type = (header >> 3) & 15u;
    const std::string where = "AV1 keyframe: OBU " + std::to_string(index) + " (type " +
                              std::to_string(type) + ", at byte " + std::to_string(obu_start) + ")";
    if (header & 0x80) return fail(error, where + ": obu_forbidden_bit is set");
    if (header & 0x04) return fail(error, where + ": obu_extension_flag is 1 (not allowed)");
    if (!(header & 0x02)) return fail(error, where + ": obu_has_size_field is 0 (not allowed)");
    // leb128() of the AV1 spec (4.10.5): at most 8 bytes, value < 2^32.
    std::uint64_t obu_size = 0;
    bool done = false;
    for (int k = 0; k < 8 && !done; ++k) {
      if (pos >= size) return fail(error, where + ": truncated obu_size");
      const std::uint8_t byte = data[pos++];
      obu_size |= std::uint64_t(byte & 0x7F) << (7 * k);
      done = (byte & 0x80) == 0;
    }
    if (!done) return fail(error, where + ": obu_size longer than 8 bytes");
    if (obu_size > 0xFFFFFFFFu) return fail(error, where + ": obu_size exceeds 2^32 - 1");
    if (obu_size > size - pos)
      return fail(error, where + ": obu_size " + std::to_string(obu_size) +
                             " runs past the end of the payload (" + std::to_string(size - pos) +
                             " bytes left)");
    pos += std::size_t(obu_size);

    Expect next = kEnd;
    bool ok = false;
    switch (expect) {
      case kTemporalDelimiter:
        ok = type == kObuTemporalDelimiter && obu_size == 0;
        next = kSequenceHeader;
        break;
      case kSequenceHeader:
        ok = type == kObuSequenceHeader;
        next = kFrame;
        break;
      case kFrame:
        ok = type == kObuFrame || type == kObuFrameHeader;
        next = type == kObuFrame ? kEnd : kFirstTileGroup;
        break;
      case kFirstTileGroup:
      case kTileGroupOrEnd:
        ok = type == kObuTileGroup;
        next = kTileGroupOrEnd;
        break;
      case kEnd: break;
    }
    if (!ok) return fail(error, where + ": unexpected OBU, expected " + kWanted[expect]);
    expect = next;
    ++index;
  }
  if (expect != kEnd && expect != kTileGroupOrEnd)
    return fail(error,
                std::string("AV1 keyframe: payload ends where ") + kWanted[expect] + " OBU was expected");
  return true;
}

// dav1d's log messages go into the error text instead of stderr (the first
// few, joined by "; ").
struct LogSink {
  std::string text;
  int count = 0;
};

#if defined(__GNUC__)
__attribute__((format(printf, 2, 0)))
#endif
void log_callback(void* cookie, const char* format, va_list ap) {
  LogSink& log = *static_cast<LogSink*>(cookie);
  if (++log.count > 4) return;
  char buffer[256];
  std::vsnprintf(buffer, sizeof buffer, format, ap);
  // dav1d (C) calls this: an exception (bad_alloc) must not unwind through
  // it, which would skip its cleanup and leak its memory. Out of memory
  // only loses the message.
  try {
    std::string line = buffer;
    while (!line.empty() && (line.back() == '\n' || line.back() == '\r')) line.pop_back();
    if (!log.text.empty()) log.text += "; ";
    log.text += line;
  } catch (...) {
  }
}

void no_free(const std::uint8_t*, void*) {}  // the payload belongs to the caller

struct Dav1dSession {
  Dav1dContext* context = nullptr;
  Dav1dData data{};
  Dav1dPicture picture{};
  bool have_picture = false;
  ~Dav1dSession() {
    if (have_picture) dav1d_picture_unref(&picture);
    dav1d_data_unref(&data);  // no-op once dav1d consumed it
    if (context) dav1d_close(&context);
  }
};

std::string dav1d_failure(const char* what, int code, const LogSink& log) {
  std::string message = std::string("AV1 keyframe: ") + what + " failed (" + std::strerror(-code) + ")";
  if (!log.text.empty()) message += ": dav1d: " + log.text;
  return message;
}

// Asks dav1d for a picture: EAGAIN is no picture and no error; the first
// picture is kept in the session, a second one is an error.
bool take_picture(Dav1dSession& s, const LogSink& log, std::string& error) {
  Dav1dPicture picture{};
  const int r = dav1d_get_picture(s.context, &picture);
  if (r == DAV1D_ERR(EAGAIN)) return true;
  if (r < 0) return fail(error, dav1d_failure("dav1d_get_picture", r, log));
  if (s.have_picture) {
    dav1d_picture_unref(&picture);
    return fail(error, "AV1 keyframe: payload decodes to more than one picture");
  }
  s.picture = picture;
  s.have_picture = true;
  return true;
}

bool check_picture(const Dav1dPicture& p, int width, int height, std::string& error) {
  const Dav1dSequenceHeader* seq = p.seq_hdr;
  if (seq == nullptr || p.frame_hdr == nullptr)
    return fail(error, "AV1 keyframe: decoded picture carries no sequence or frame header");
  if (seq->profile != 1)
    return fail(error, "AV1 keyframe: seq_profile is " + std::to_string(seq->profile) + ", expected 1");
  if (p.p.layout != DAV1D_PIXEL_LAYOUT_I444 || seq->layout != DAV1D_PIXEL_LAYOUT_I444)
    return fail(error,
                "AV1 keyframe: picture is not 4:4:4 (mono_chrome 0, subsampling_x 0, subsampling_y 0)");
  if (p.p.bpc != 8 || seq->hbd != 0)
    return fail(error, "AV1 keyframe: BitDepth is " + std::to_string(p.p.bpc) + ", expected 8");
  if (seq->mtrx != DAV1D_MC_SMPTE_YCGCO)
    return fail(error, "AV1 keyframe: matrix_coefficients is " + std::to_string(int(seq->mtrx)) +
                           ", expected 8 (YCgCo)");
  if (seq->color_range != 1) return fail(error, "AV1 keyframe: color_range is 0, expected 1 (full range)");
  if (seq->film_grain_present) return fail(error, "AV1 keyframe: film_grain_params_present is 1, expected 0");
  if (p.frame_hdr->frame_type != DAV1D_FRAME_TYPE_KEY)
    return fail(error, "AV1 keyframe: frame_type is " + std::to_string(int(p.frame_hdr->frame_type)) +
                           ", expected KEY_FRAME (0)");
  if (p.p.w != width || p.p.h != height)
    return fail(error, "AV1 keyframe: picture is " + size_text(p.p.w, p.p.h) + ", expected " +
                           size_text(width, height));
  if (p.data[0] == nullptr || p.data[1] == nullptr || p.data[2] == nullptr)
    return fail(error, "AV1 keyframe: decoded picture has no pixel data");
  return true;
}

std::uint8_t clamp8(int v) {
  return static_cast<std::uint8_t>(v < 0 ? 0 : (v > 255 ? 255 : v));
}

// The normative inverse YCgCo: cg = Cg - 128, co = Co - 128, t = Y - cg,
// G = Y + cg, R = t + co, B = t - co, each clamped to [0, 255].
void ycgco_to_rgb(const Dav1dPicture& p, int width, int height, RgbImage& out) {
  out.width = width;
  out.height = height;
  out.pixels.resize(std::size_t(width) * std::size_t(height) * 3);
  const auto* y_plane = static_cast<const std::uint8_t*>(p.data[0]);
  const auto* cg_plane = static_cast<const std::uint8_t*>(p.data[1]);
  const auto* co_plane = static_cast<const std::uint8_t*>(p.data[2]);
  std::uint8_t* dst = out.pixels.data();
  for (int j = 0; j < height; ++j) {
    const std::uint8_t* yr = y_plane + std::ptrdiff_t(j) * p.stride[0];
    const std::uint8_t* gr = cg_plane + std::ptrdiff_t(j) * p.stride[1];
    const std::uint8_t* orow = co_plane + std::ptrdiff_t(j) * p.stride[1];
    for (int i = 0; i < width; ++i) {
      const int y = yr[i], cg = gr[i] - 128, co = orow[i] - 128;
      const int t = y - cg;
      *dst++ = clamp8(t + co);
      *dst++ = clamp8(y + cg);
      *dst++ = clamp8(t - co);
    }
  }
}

bool decode_av1(const std::uint8_t* data, std::size_t size, int width, int height, RgbImage& out,
                std::string& error, int threads) {
  if (size == 0 || data == nullptr) return fail(error, "AV1 keyframe: empty payload");
  if (width > kAv1MaxDimension || height > kAv1MaxDimension)
    return fail(error, "AV1 keyframe: " + size_text(width, height) + " exceeds the AV1 limit of 65536");
  if (!check_obus(data, size, error)) return false;

  LogSink log;
  Dav1dSettings settings;
  dav1d_default_settings(&settings);
  settings.n_threads = std::clamp(threads, 1, 256);
  settings.max_frame_delay = 1;  // one frame in flight: the picture is ready when the data is consumed
  settings.apply_grain = 0;
  settings.all_layers = 0;
  settings.operating_point = 0;
  // dav1d refuses any frame larger than the expected one before allocating it.
  const std::uint64_t pixels = std::uint64_t(width) * std::uint64_t(height);
  settings.frame_size_limit = pixels > 0xFFFFFFFFu ? 0xFFFFFFFFu : unsigned(pixels);
  settings.strict_std_compliance = 1;
  settings.logger.cookie = &log;
  settings.logger.callback = log_callback;

  Dav1dSession s;
  int r = dav1d_open(&s.context, &settings);
  if (r < 0) return fail(error, dav1d_failure("dav1d_open", r, log));
  r = dav1d_data_wrap(&s.data, data, size, no_free, nullptr);
  if (r < 0) return fail(error, dav1d_failure("dav1d_data_wrap", r, log));

  // Send until dav1d has consumed everything, taking pictures whenever it
  // asks for that (EAGAIN), then drain.
  while (s.data.sz > 0) {
    const std::size_t before = s.data.sz;
    r = dav1d_send_data(s.context, &s.data);
    if (r < 0 && r != DAV1D_ERR(EAGAIN)) return fail(error, dav1d_failure("dav1d_send_data", r, log));
    const bool had_picture = s.have_picture;
    if (!take_picture(s, log, error)) return false;
    // Neither consumed data nor produced a picture: dav1d cannot go on.
    if (r == DAV1D_ERR(EAGAIN) && s.data.sz == before && had_picture == s.have_picture)
      return fail(error, "AV1 keyframe: dav1d made no progress on the payload");
  }
  for (;;) {
    const bool had_picture = s.have_picture;
    if (!take_picture(s, log, error)) return false;
    if (had_picture == s.have_picture) break;  // EAGAIN: drained
  }
  if (!s.have_picture) return fail(error, "AV1 keyframe: payload decodes to no picture");
  if (!check_picture(s.picture, width, height, error)) return false;
  ycgco_to_rgb(s.picture, width, height, out);
  return true;
}

}  // namespace

void lossless_reconstruct(const std::uint8_t* residuals, int width, int height, RgbImage& out) {
  std::vector<std::uint8_t> planes(residuals, residuals + std::size_t(width) * std::size_t(height) * 3);
  reconstruct_in_place(planes.data(), width, height, out);
}

bool decode_keyframe(std::uint8_t codec, const std::uint8_t* data, std::size_t size, int width, int height,
                     RgbImage& out, std::string& error, int threads) {
  error.clear();
  if (width <= 0 || height <= 0)
    return fail(error, "keyframe: invalid expected size " + size_text(width, height));
  switch (codec) {
    case kKeyframeLossless: return decode_lossless(data, size, width, height, out, error);
    case kKeyframeAv1: return decode_av1(data, size, width, height, out, error, threads);
    default:
      return fail(error, "keyframe: unknown codec " + std::to_string(codec) + " (0 = lossless, 1 = AV1)");
  }
}

}  // namespace mm::core
