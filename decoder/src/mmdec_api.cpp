// The public C API over the C++ internals: the functions of a whole stream
// in memory (mmdec_stream_api.cpp has the streaming ones). Nothing here may
// throw across the boundary: every entry point catches and turns failures
// into error codes.
#include <cstddef>
#include <cstring>
#include <string>

#include "mmdec_context.h"
#include "picture_ref.h"

using mm::dec::StreamSession;
using mm::dec::api::guarded;

// The settings' layout, as mmdec.h states it for each data model.
static_assert(offsetof(MmdecSettings, max_pixels) == 8 && offsetof(MmdecSettings, allocator) == 16);
static_assert(sizeof(void*) != 8 ||
              (offsetof(MmdecSettings, logger_cookie) == 40 && offsetof(MmdecSettings, logger) == 48 &&
               offsetof(MmdecSettings, max_frame_delay) == 56 &&
               offsetof(MmdecSettings, output_alpha) == 60 && offsetof(MmdecSettings, reserved) == 64 &&
               sizeof(MmdecSettings) == 72));
static_assert(sizeof(void*) != 4 ||
              (offsetof(MmdecSettings, logger_cookie) == 28 && offsetof(MmdecSettings, logger) == 32 &&
               offsetof(MmdecSettings, max_frame_delay) == 36 &&
               offsetof(MmdecSettings, output_alpha) == 40 && offsetof(MmdecSettings, reserved) == 44));
static_assert(sizeof(void (*)(void)) == sizeof(void*));
// Pictures of programs built against 0.1.0 end at `ref`.
static_assert(mm::dec::api::kPictureV1Size == offsetof(MmdecPicture, ref) + sizeof(void*));

namespace mm::dec::api {

int status_code(MmdecContext* c, StreamSession::Status s, std::string& error) {
  switch (s) {
    case StreamSession::Status::ok: return 0;
    case StreamSession::Status::again: return MMDEC_ERR(EAGAIN);
    case StreamSession::Status::end: return MMDEC_ERR(ENODATA);
    case StreamSession::Status::stopped: return MMDEC_ERR(EBADMSG);
    case StreamSession::Status::failed: c->fail(std::move(error)); return MMDEC_ERR(EBADMSG);
    case StreamSession::Status::misuse: c->fail(std::move(error)); return MMDEC_ERR(EINVAL);
  }
  return MMDEC_ERR(EINVAL);
}

}  // namespace mm::dec::api

namespace {

// A decoded image as a picture of the 0.1.0 functions: only the fields
// their callers have are written.
int hand_out(MmdecContext* c, mm::RgbImage&& img, std::uint32_t frame_index, MmdecPicture* out) {
  MmdecPicture p;
  std::string why;
  const int rc = mm::dec::api::make_picture(std::move(img), c->allocator, frame_index, {}, p, why,
                                            mm::dec::api::picture_alpha(c), c->pool);
  if (rc < 0) {
    if (!why.empty()) c->fail(std::move(why));
    return rc;
  }
  std::memcpy(out, &p, mm::dec::api::kPictureV1Size);
  return 0;
}

}  // namespace

extern "C" {

const char* mmdec_version(void) {
  return MMDEC_VERSION_STRING;
}

void mmdec_default_settings(MmdecSettings* s) {
  if (!s) return;
  std::memset(s, 0, sizeof *s);
}

int mmdec_open(MmdecContext** out, const uint8_t* data, size_t size, const MmdecSettings* s) {
  if (!out) return MMDEC_ERR(EINVAL);
  *out = nullptr;
  if ((!data && size) || !s || !mm::dec::api::settings_valid(*s)) return MMDEC_ERR(EINVAL);
  int code = 0;
  MmdecContext* c = mm::dec::api::new_context(*s, code);
  if (!c) return code;
  *out = c;
  return guarded(c, "mmdec_open", [&] {
    std::string why;
    if (!c->session.open_whole(data, size, why)) {
      c->fail(std::move(why));
      return MMDEC_ERR(EBADMSG);
    }
    c->opened = true;
    return 0;
  });
}

int mmdec_get_info(const MmdecContext* c, MmdecStreamInfo* info) {
  if (!c || !c->opened || !info) return MMDEC_ERR(EINVAL);
  const mm::bs::StreamScanner& records = c->session.records();
  if (!records.has_header()) return MMDEC_ERR(EAGAIN);
  std::memset(info, 0, sizeof *info);
  const mm::bs::SequenceHeader& h = records.header();
  info->width = h.width;
  info->height = h.height;
  info->frame_count = h.frame_count;
  info->frame_rate_num = h.frame_rate_num;
  info->frame_rate_den = h.frame_rate_den;
  info->node_count = h.node_count;
  info->face_count = h.face_count;
  info->version_major = std::uint32_t(records.version_major());
  info->version_minor = std::uint32_t(records.version_minor());
  info->has_alpha = h.alpha ? 1 : 0;
  return 0;
}

int mmdec_get_frame_info(const MmdecContext* c, uint32_t frame_index, MmdecFrameInfo* info) {
  if (!c || !c->opened || !info) return MMDEC_ERR(EINVAL);
  const mm::bs::StreamScanner& records = c->session.records();
  if (!records.has_header()) return MMDEC_ERR(EAGAIN);
  if (frame_index >= records.header().frame_count) return MMDEC_ERR(EINVAL);
  const mm::bs::FrameRecord* f = records.frame(frame_index);
  if (!f) return MMDEC_ERR(EAGAIN);
  info->kind = f->type == mm::bs::FrameType::node ? MMDEC_FRAME_NODE : MMDEC_FRAME_FACE;
  info->ref_id = f->ref_id;
  info->t = f->t;
  return 0;
}

int mmdec_decode_frame(MmdecContext* c, uint32_t frame_index, MmdecPicture* out) {
  if (!c || !c->opened || !out) return MMDEC_ERR(EINVAL);
  std::memset(out, 0, mm::dec::api::kPictureV1Size);
  return guarded(c, "mmdec_decode_frame", [&] {
    mm::RgbImage img = mm::dec::api::output_image(c);
    std::string why;
    const int rc = mm::dec::api::status_code(c, c->session.decode_frame(frame_index, img, why), why);
    if (rc < 0) c->pool->give(std::move(img.pixels));
    return rc < 0 ? rc : hand_out(c, std::move(img), frame_index, out);
  });
}

int mmdec_synthesize(MmdecContext* c, uint32_t face_id, uint32_t t, MmdecPicture* out) {
  if (!c || !c->opened || !out) return MMDEC_ERR(EINVAL);
  std::memset(out, 0, mm::dec::api::kPictureV1Size);
  return guarded(c, "mmdec_synthesize", [&] {
    mm::RgbImage img = mm::dec::api::output_image(c);
    std::string why;
    const int rc = mm::dec::api::status_code(c, c->session.synthesize(face_id, t, 0, img, why), why);
    if (rc < 0) c->pool->give(std::move(img.pixels));
    return rc < 0 ? rc : hand_out(c, std::move(img), UINT32_MAX, out);
  });
}

int mmdec_synthesize_at(MmdecContext* c, uint32_t face_id, uint32_t t, uint32_t t2, MmdecPicture* out) {
  if (!c || !c->opened || !out) return MMDEC_ERR(EINVAL);
  std::memset(out, 0, sizeof(*out));
  return guarded(c, "mmdec_synthesize_at", [&] {
    mm::RgbImage img = mm::dec::api::output_image(c);
    std::string why;
    const int rc = mm::dec::api::status_code(c, c->session.synthesize(face_id, t, t2, img, why), why);
    if (rc < 0) c->pool->give(std::move(img.pixels));
    return rc < 0 ? rc : hand_out(c, std::move(img), UINT32_MAX, out);
  });
}

int mmdec_synthesize_camera(MmdecContext* c, const MmdecCamera* camera, MmdecPicture* out,
                            MmdecViewPlace* place) {
  if (!c || !c->opened || !camera || !out) return MMDEC_ERR(EINVAL);
  std::memset(out, 0, sizeof(*out));
  if (place) *place = MmdecViewPlace{};
  return guarded(c, "mmdec_synthesize_camera", [&] {
    mm::dec::ViewCamera cam;
    cam.fx = camera->fx;
    cam.fy = camera->fy;
    cam.cx = camera->cx;
    cam.cy = camera->cy;
    std::copy(camera->cam_to_world, camera->cam_to_world + 12, cam.cam_to_world.begin());
    std::string why;
    if (!mm::dec::valid_camera(cam, why)) {
      c->fail("mmdec_synthesize_camera: " + why);
      return MMDEC_ERR(EINVAL);
    }
    mm::RgbImage img = mm::dec::api::output_image(c);
    mm::dec::CameraPlacement where;
    const int rc = mm::dec::api::status_code(c, c->session.synthesize_camera(cam, img, where, why), why);
    if (rc < 0) {
      c->pool->give(std::move(img.pixels));
      return rc;
    }
    if (place) {
      place->face_id = where.face_id;
      place->t = where.t;
      place->t2 = where.t2;
      place->distance = where.distance;
    }
    return hand_out(c, std::move(img), UINT32_MAX, out);
  });
}

int mmdec_motion_extent(MmdecContext* c, uint32_t face_id, uint32_t t0, uint32_t t1, double* pixels) {
  if (!c || !c->opened || !pixels) return MMDEC_ERR(EINVAL);
  *pixels = 0;
  return guarded(c, "mmdec_motion_extent", [&] {
    std::string why;
    return mm::dec::api::status_code(c, c->session.motion_extent(face_id, t0, t1, *pixels, why), why);
  });
}

void mmdec_picture_unref(MmdecPicture* p) {
  if (p) mm::dec::api::drop_reference(*p);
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
    case MMDEC_ERR(EAGAIN): return "try again: send more data, or get the pictures ready first";
    case MMDEC_ERR(ENODATA): return "end of stream: every picture has been returned";
    default: return "unknown error";
  }
}

void mmdec_close(MmdecContext** c) {
  if (!c) return;
  delete *c;
  *c = nullptr;
}

}  // extern "C"
