// The page's glue to libmmdec (scripts/build-wasm links it into mmdec.wasm):
// a handle holding one context and its last picture, so that the worker
// (worker.js) calls a few functions with numbers and reads the pixels and
// the MD5 straight out of the module's memory. Only the public C API
// (mmdec/mmdec.h) is used; MD5s are the project's (analysis/src/md5.cpp),
// of the rows as spec.md "Output and MD5" defines them.
#include <emscripten/emscripten.h>
#include <mmdec/mmdec.h>

#include <cstring>
#include <string>
#include <vector>

#include "mm/analysis/md5.h"

namespace {

struct Handle {
  MmdecContext* ctx = nullptr;
  MmdecPicture pic{};
  bool have_pic = false;
  std::vector<std::uint8_t> rgba;  // the picture as canvas ImageData wants it
  char md5[33] = {0};
  std::string error;
};

void drop_picture(Handle* h) {
  if (h->have_pic) mmdec_picture_unref(&h->pic);
  h->have_pic = false;
}

// flags: 1 = fill rgba (opaque for RGB24), 2 = compute the MD5.
int finish(Handle* h, int r, int flags) {
  if (r < 0) {
    h->have_pic = false;
    h->error = mmdec_last_error(h->ctx);
    if (h->error.empty()) h->error = mmdec_error_string(r);
    return r;
  }
  h->have_pic = true;
  const MmdecPicture& p = h->pic;
  const std::size_t bpp = p.format == MMDEC_PIXEL_RGBA32 ? 4 : 3;
  if (flags & 2) {
    const std::string s = mm::analysis::md5_of_rows(p.data, p.stride, std::size_t(p.width) * bpp, p.height);
    std::memcpy(h->md5, s.c_str(), 33);
  }
  if (flags & 1) {
    h->rgba.resize(std::size_t(p.width) * p.height * 4);
    std::uint8_t* o = h->rgba.data();
    for (std::uint32_t y = 0; y < p.height; ++y) {
      const std::uint8_t* s = p.data + std::ptrdiff_t(y) * p.stride;
      if (bpp == 4) {
        std::memcpy(o, s, std::size_t(p.width) * 4);
        o += std::size_t(p.width) * 4;
      } else {
        for (std::uint32_t x = 0; x < p.width; ++x, s += 3, o += 4) {
          o[0] = s[0], o[1] = s[1], o[2] = s[2], o[3] = 255;
        }
      }
    }
  }
  return 0;
}

}  // namespace

extern "C" {

// Opens a whole stream (copied); returns a handle even on failure (read
// mmw_error, then mmw_close). One decoder thread: the module has no threads.
EMSCRIPTEN_KEEPALIVE Handle* mmw_open(const std::uint8_t* data, std::size_t size, int output_alpha) {
  Handle* h = new Handle;
  MmdecSettings s;
  mmdec_default_settings(&s);
  s.n_threads = 1;
  s.output_alpha = output_alpha ? 1u : 0u;
  const int r = mmdec_open(&h->ctx, data, size, &s);
  if (r < 0) {
    h->error = h->ctx ? mmdec_last_error(h->ctx) : mmdec_error_string(r);
    if (h->error.empty()) h->error = mmdec_error_string(r);
    mmdec_close(&h->ctx);
  }
  return h;
}

EMSCRIPTEN_KEEPALIVE int mmw_ok(const Handle* h) {
  return h->ctx != nullptr;
}
EMSCRIPTEN_KEEPALIVE const char* mmw_error(const Handle* h) {
  return h->error.c_str();
}

// out[0..9]: width, height, frame_count, frame_rate_num, frame_rate_den,
// node_count, face_count, version_major, version_minor, has_alpha.
EMSCRIPTEN_KEEPALIVE int mmw_info(const Handle* h, std::uint32_t* out) {
  MmdecStreamInfo i;
  const int r = mmdec_get_info(h->ctx, &i);
  if (r < 0) return r;
  const std::uint32_t v[10] = {i.width,          i.height,     i.frame_count, i.frame_rate_num,
                               i.frame_rate_den, i.node_count, i.face_count,  i.version_major,
                               i.version_minor,  i.has_alpha};
  std::memcpy(out, v, sizeof v);
  return 0;
}

// out[0..2]: kind (0 node, 1 face), ref_id, t (1/65536).
EMSCRIPTEN_KEEPALIVE int mmw_frame_info(const Handle* h, std::uint32_t frame, std::uint32_t* out) {
  MmdecFrameInfo f;
  const int r = mmdec_get_frame_info(h->ctx, frame, &f);
  if (r < 0) return r;
  out[0] = std::uint32_t(f.kind), out[1] = f.ref_id, out[2] = f.t;
  return 0;
}

EMSCRIPTEN_KEEPALIVE int mmw_decode(Handle* h, std::uint32_t frame, int flags) {
  drop_picture(h);
  return finish(h, mmdec_decode_frame(h->ctx, frame, &h->pic), flags);
}

EMSCRIPTEN_KEEPALIVE int mmw_synthesize(Handle* h, std::uint32_t face, std::uint32_t t, int flags) {
  drop_picture(h);
  return finish(h, mmdec_synthesize(h->ctx, face, t, &h->pic), flags);
}

EMSCRIPTEN_KEEPALIVE std::uint32_t mmw_width(const Handle* h) {
  return h->have_pic ? h->pic.width : 0;
}
EMSCRIPTEN_KEEPALIVE std::uint32_t mmw_height(const Handle* h) {
  return h->have_pic ? h->pic.height : 0;
}
EMSCRIPTEN_KEEPALIVE const std::uint8_t* mmw_rgba(const Handle* h) {
  return h->rgba.data();
}
EMSCRIPTEN_KEEPALIVE const char* mmw_md5(const Handle* h) {
  return h->md5;
}

EMSCRIPTEN_KEEPALIVE void mmw_close(Handle* h) {
  if (!h) return;
  drop_picture(h);
  mmdec_close(&h->ctx);
  delete h;
}

}  // extern "C"
