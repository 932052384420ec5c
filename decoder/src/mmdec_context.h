// The C API's context and what its entry points share (mmdec_api.cpp: the
// whole-stream functions; mmdec_stream_api.cpp: streaming). Nothing may
// throw across the boundary: every entry point runs in guarded().
#pragma once

#include <cerrno>
#include <new>
#include <string>

#include "mmdec/mmdec.h"
#include "stream_session.h"

struct MmdecContext {
  explicit MmdecContext(const MmdecSettings& s)
      : session({s.n_threads > 0 ? s.n_threads : 1, s.max_pixels, s.max_frame_delay}),
        allocator(s.allocator),
        logger_cookie(s.logger_cookie),
        logger(s.logger) {}

  // Every message mmdec_last_error() gives goes to the logger too.
  void fail(std::string message) {
    last_error = std::move(message);
    if (logger) logger(logger_cookie, MMDEC_LOG_ERROR, last_error.c_str());
  }

  mm::dec::StreamSession session;
  MmdecPicAllocator allocator;
  void* logger_cookie;
  void (*logger)(void*, int, const char*);
  std::string last_error;
  // A context whose open failed only answers mmdec_last_error(): its stream
  // was not (fully) validated, so nothing may be decoded from it.
  bool opened = false;
};

namespace mm::dec::api {

// Runs an entry point's body, turning exceptions into error codes.
template <class F>
int guarded(MmdecContext* c, F&& f) {
  try {
    return f();
  } catch (const std::bad_alloc&) {
    if (c) c->fail("out of memory");
    return MMDEC_ERR(ENOMEM);
  } catch (const std::exception& e) {
    if (c) c->fail(e.what());
    return MMDEC_ERR(EINVAL);
  }
}

// Settings the library cannot use: an allocator with one callback only.
inline bool settings_valid(const MmdecSettings& s) {
  return !s.allocator.alloc_picture == !s.allocator.release_picture;
}

// A new context, or nullptr with the code (its constructor allocates, and
// its bad_alloc must not escape).
inline MmdecContext* new_context(const MmdecSettings& s, int& code) {
  MmdecContext* c = nullptr;
  code = guarded(nullptr, [&] {
    c = new MmdecContext(s);
    return 0;
  });
  return c;
}

// The C code of a session's status; a new message goes to the logger.
int status_code(MmdecContext* c, mm::dec::StreamSession::Status s, std::string& error);

}  // namespace mm::dec::api
