// The public C API over the C++ internals. Nothing here may throw across the
// boundary: every entry point catches and turns failures into error codes.
#include <cerrno>
#include <cstring>
#include <new>
#include <string>

#include "mmdec/mmdec.h"
#include "stream_decoder.h"

struct MmdecContext {
  mm::dec::StreamDecoder decoder;
  std::string last_error;
  // A context whose open failed only answers mmdec_last_error(): its stream
  // was not (fully) validated, so nothing may be decoded from it.
  bool opened = false;
};

namespace {

struct PictureRef {
  mm::RgbImage image;
};

int fill_picture(mm::RgbImage&& img, std::uint32_t frame_index, MmdecPicture* out) {
  auto* ref = new (std::nothrow) PictureRef{std::move(img)};
  if (!ref) return MMDEC_ERR(ENOMEM);
  out->data = ref->image.pixels.data();
  out->stride = ptrdiff_t(ref->image.width) * 3;
  out->width = std::uint32_t(ref->image.width);
  out->height = std::uint32_t(ref->image.height);
  out->format = MMDEC_PIXEL_RGB24;
  out->frame_index = frame_index;
  out->ref = ref;
  return 0;
}

template <class F>
int guarded(MmdecContext* c, F&& f) {
  try {
    return f();
  } catch (const std::bad_alloc&) {
    if (c) c->last_error = "out of memory";
    return MMDEC_ERR(ENOMEM);
  } catch (const std::exception& e) {
    if (c) c->last_error = e.what();
    return MMDEC_ERR(EINVAL);
  }
}

}  // namespace

extern "C" {

const char* mmdec_version(void) {
  return "0.1.0";
}

void mmdec_default_settings(MmdecSettings* s) {
  if (!s) return;
  std::memset(s, 0, sizeof *s);
}

int mmdec_open(MmdecContext** out, const uint8_t* data, size_t size, const MmdecSettings* s) {
  if (!out) return MMDEC_ERR(EINVAL);
  *out = nullptr;
  if ((!data && size) || !s) return MMDEC_ERR(EINVAL);
  // Not new (std::nothrow): the context's constructor allocates too
  // (libstdc++'s std::deque does), and its bad_alloc must not escape.
  MmdecContext* c = nullptr;
  const int made = guarded(nullptr, [&] {
    c = new MmdecContext;
    return 0;
  });
  if (made < 0) return made;
  *out = c;
  return guarded(c, [&] {
    c->decoder.threads = s->n_threads > 0 ? s->n_threads : 1;
    if (!c->decoder.open(data, size, s->max_pixels, c->last_error)) return MMDEC_ERR(EBADMSG);
    c->opened = true;
    return 0;
  });
}

int mmdec_get_info(const MmdecContext* c, MmdecStreamInfo* info) {
  if (!c || !c->opened || !info) return MMDEC_ERR(EINVAL);
  std::memset(info, 0, sizeof *info);
  const mm::bs::SequenceHeader& h = c->decoder.map().header;
  info->width = h.width;
  info->height = h.height;
  info->frame_count = h.frame_count;
  info->frame_rate_num = h.frame_rate_num;
  info->frame_rate_den = h.frame_rate_den;
  info->node_count = h.node_count;
  info->face_count = h.face_count;
  info->version_major = mm::bs::kVersionMajor;
  info->version_minor = std::uint32_t(c->decoder.version_minor());
  return 0;
}

int mmdec_get_frame_info(const MmdecContext* c, uint32_t frame_index, MmdecFrameInfo* info) {
  if (!c || !c->opened || !info || frame_index >= c->decoder.map().frames.size()) return MMDEC_ERR(EINVAL);
  const mm::bs::FrameRecord& f = c->decoder.map().frames[frame_index];
  info->kind = f.type == mm::bs::FrameType::node ? MMDEC_FRAME_NODE : MMDEC_FRAME_FACE;
  info->ref_id = f.ref_id;
  info->t = f.t;
  return 0;
}

int mmdec_decode_frame(MmdecContext* c, uint32_t frame_index, MmdecPicture* out) {
  if (!c || !c->opened || !out) return MMDEC_ERR(EINVAL);
  std::memset(out, 0, sizeof *out);
  return guarded(c, [&] {
    mm::RgbImage img;
    if (!c->decoder.decode_frame(frame_index, img, c->last_error)) return MMDEC_ERR(EBADMSG);
    return fill_picture(std::move(img), frame_index, out);
  });
}

int mmdec_synthesize(MmdecContext* c, uint32_t face_id, uint32_t t, MmdecPicture* out) {
  if (!c || !c->opened || !out) return MMDEC_ERR(EINVAL);
  std::memset(out, 0, sizeof *out);
  return guarded(c, [&] {
    mm::RgbImage img;
    if (!c->decoder.synthesize_view(face_id, t, img, c->last_error)) return MMDEC_ERR(EBADMSG);
    return fill_picture(std::move(img), UINT32_MAX, out);
  });
}

void mmdec_picture_unref(MmdecPicture* p) {
  if (!p) return;
  delete static_cast<PictureRef*>(p->ref);
  std::memset(p, 0, sizeof *p);
}

const char* mmdec_last_error(const MmdecContext* c) {
  return c ? c->last_error.c_str() : "no context";
}

const char* mmdec_error_string(int error) {
  switch (error) {
    case 0: return "success";
    case MMDEC_ERR(EINVAL): return "invalid argument";
    case MMDEC_ERR(ENOMEM): return "out of memory";
    case MMDEC_ERR(EBADMSG): return "invalid or damaged stream";
    default: return "unknown error";
  }
}

void mmdec_close(MmdecContext** c) {
  if (!c) return;
  delete *c;
  *c = nullptr;
}

}  // extern "C"
