// The C API's context and what its entry points share (mmdec_api.cpp: the
// whole-stream functions; mmdec_stream_api.cpp: streaming). Nothing may
// throw across the boundary: every entry point runs in guarded().
#pragma once

#include <cerrno>
#include <memory>
#include <new>
#include <string>
#include <vector>

#include "mmdec/mmdec.h"
#include "picture_pool.h"
#include "stream_session.h"

struct MmdecContext {
  explicit MmdecContext(const MmdecSettings& s)
      : session({s.n_threads > 0 ? s.n_threads : 1, s.max_pixels, s.max_frame_delay}),
        allocator(s.allocator),
        logger_cookie(s.logger_cookie),
        logger(s.logger),
        output_alpha(s.output_alpha != 0) {}

  // Every message mmdec_last_error() gives goes to the logger too.
  void fail(std::string message) {
    last_error = std::move(message);
    if (logger) logger(logger_cookie, MMDEC_LOG_ERROR, last_error.c_str());
  }

  mm::dec::StreamSession session;
  MmdecPicAllocator allocator;
  void* logger_cookie;
  void (*logger)(void*, int, const char*);
  bool output_alpha;  // RGBA32 pictures for streams with alpha
  // Buffers of released pictures, for the next ones (pictures keep it alive).
  std::shared_ptr<mm::dec::PicturePool> pool = std::make_shared<mm::dec::PicturePool>();
  std::string last_error;
  // A context whose open failed only answers mmdec_last_error(): its stream
  // was not (fully) validated, so nothing may be decoded from it.
  bool opened = false;
};

namespace mm::dec::api {

// The message of a std::bad_alloc: the entry point, and the frame size once
// the sequence header is known ("out of memory in mmdec_decode_frame (1920x1080
// frames)"). Building it may run out of memory too: then the bare "out of
// memory", which fits the string's own buffer and so allocates nothing.
inline void fail_out_of_memory(MmdecContext* c, const char* where) noexcept {
  if (!c) return;
  try {
    std::string message = std::string("out of memory in ") + where;
    const mm::bs::StreamScanner& records = c->session.records();
    if (records.has_header())
      message += " (" + std::to_string(records.header().width) + "x" +
                 std::to_string(records.header().height) + " frames)";
    c->fail(std::move(message));
  } catch (...) {
    c->last_error = "out of memory";
    if (c->logger) c->logger(c->logger_cookie, MMDEC_LOG_ERROR, c->last_error.c_str());
  }
}

// Runs the body of the entry point `where`, turning exceptions into error
// codes.
template <class F>
int guarded(MmdecContext* c, const char* where, F&& f) {
  try {
    return f();
  } catch (const std::bad_alloc&) {
    fail_out_of_memory(c, where);
    return MMDEC_ERR(ENOMEM);
  } catch (const std::exception& e) {
    if (c) c->fail(e.what());
    return MMDEC_ERR(EINVAL);
  }
}

// The alpha plane a picture of `c` carries (RGBA32), or null (RGB24).
inline const std::vector<std::uint8_t>* picture_alpha(const MmdecContext* c) {
  const mm::bs::StreamScanner& records = c->session.records();
  return c->output_alpha && records.has_header() && records.header().alpha ? &c->session.alpha() : nullptr;
}

// The image a picture of `c` is decoded into: a pooled buffer of the
// stream's frame size once that is known.
inline mm::RgbImage output_image(MmdecContext* c) {
  const mm::bs::StreamScanner& records = c->session.records();
  if (!records.has_header()) return {};
  return c->pool->take_image(int(records.header().width), int(records.header().height));
}

// Settings the library cannot use: an allocator with one callback only.
inline bool settings_valid(const MmdecSettings& s) {
  return !s.allocator.alloc_picture == !s.allocator.release_picture;
}

// A new context, or nullptr with the code (its constructor allocates, and
// its bad_alloc must not escape).
inline MmdecContext* new_context(const MmdecSettings& s, int& code) {
  MmdecContext* c = nullptr;
  code = guarded(nullptr, "mmdec_open", [&] {
    c = new MmdecContext(s);
    return 0;
  });
  return c;
}

// The C code of a session's status; a new message goes to the logger.
int status_code(MmdecContext* c, mm::dec::StreamSession::Status s, std::string& error);

}  // namespace mm::dec::api
