// Owners of the public C API's handles: a context closed and a picture
// released on every path out of the scope that holds them.
#pragma once

#include <cstddef>
#include <cstdint>

#include "mmdec/mmdec.h"

namespace mm::cli {

// An MmdecContext*, closed by the destructor (mmdec_close accepts a context
// that failed to open, whose mmdec_last_error() says why).
class Decoder {
 public:
  Decoder() = default;
  Decoder(const Decoder&) = delete;
  Decoder& operator=(const Decoder&) = delete;
  ~Decoder() { mmdec_close(&ctx_); }

  // mmdec_open on `data`, which must outlive the context.
  int open(const std::uint8_t* data, std::size_t size, const MmdecSettings& settings) {
    mmdec_close(&ctx_);
    return mmdec_open(&ctx_, data, size, &settings);
  }
  MmdecContext* get() const { return ctx_; }
  // mmdec_last_error(), or the name of `error` when there is no context.
  const char* error(int error) const { return ctx_ ? mmdec_last_error(ctx_) : mmdec_error_string(error); }

 private:
  MmdecContext* ctx_ = nullptr;
};

// A decoded picture (a reference the library counts), released by the
// destructor or the next decode.
class Picture {
 public:
  Picture() = default;
  Picture(const Picture&) = delete;
  Picture& operator=(const Picture&) = delete;
  ~Picture() { reset(); }

  int decode(MmdecContext* ctx, std::uint32_t frame) {
    reset();
    return hold(mmdec_decode_frame(ctx, frame, &pic_));
  }
  int synthesize_camera(MmdecContext* ctx, const MmdecCamera& camera, MmdecViewPlace* place) {
    reset();
    return hold(mmdec_synthesize_camera(ctx, &camera, &pic_, place));
  }
  int synthesize(MmdecContext* ctx, std::uint32_t face, std::uint32_t t) {
    reset();
    return hold(mmdec_synthesize(ctx, face, t, &pic_));
  }
  const MmdecPicture& operator*() const { return pic_; }
  const MmdecPicture* operator->() const { return &pic_; }
  void reset() {
    if (held_) mmdec_picture_unref(&pic_);
    held_ = false;
  }

 private:
  int hold(int r) {
    held_ = r >= 0;
    return r;
  }
  MmdecPicture pic_{};
  bool held_ = false;
};

}  // namespace mm::cli
