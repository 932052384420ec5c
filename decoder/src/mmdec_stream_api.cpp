// The streaming half of the C API (mmdec.h): a stream sent in pieces, its
// pictures returned in frame_index order, seeking, the frame delay and
// picture references.
#include <cstring>
#include <string>

#include "mmdec_context.h"
#include "picture_ref.h"

using mm::dec::api::guarded;
using mm::dec::api::status_code;

extern "C" {

int mmdec_open_stream(MmdecContext** out, const MmdecSettings* s) {
  if (!out) return MMDEC_ERR(EINVAL);
  *out = nullptr;
  if (!s || !mm::dec::api::settings_valid(*s)) return MMDEC_ERR(EINVAL);
  int code = 0;
  MmdecContext* c = mm::dec::api::new_context(*s, code);
  if (!c) return code;
  c->opened = true;
  *out = c;
  return 0;
}

int mmdec_send_data(MmdecContext* c, const uint8_t* data, size_t size, const MmdecDataProps* props) {
  if (!c || !c->opened || (!data && size)) return MMDEC_ERR(EINVAL);
  return guarded(c, "mmdec_send_data", [&] {
    std::string why;
    if (!data) return status_code(c, c->session.drain(why), why);
    mm::dec::PacketProps p;
    if (props) p = {props->timestamp, props->user_data};
    return status_code(c, c->session.send(data, size, p, why), why);
  });
}

int mmdec_get_picture(MmdecContext* c, MmdecPicture* out) {
  if (!c || !c->opened || !out) return MMDEC_ERR(EINVAL);
  std::memset(out, 0, sizeof *out);
  return guarded(c, "mmdec_get_picture", [&] {
    mm::RgbImage img = mm::dec::api::output_image(c);
    mm::dec::FrameSchedule::Entry which;
    std::string why;
    const int rc = status_code(c, c->session.peek_picture(img, which, why), why);
    if (rc < 0) {
      c->pool->give(std::move(img.pixels));  // EAGAIN comes often: keep the buffer
      return rc;
    }
    const int made = mm::dec::api::make_picture(std::move(img), c->allocator, which.frame_index, which.props,
                                                *out, why, mm::dec::api::picture_alpha(c), c->pool);
    if (made < 0) {
      if (!why.empty()) c->fail(std::move(why));
      return made;  // the frame stays next
    }
    c->session.pop_picture();
    return 0;
  });
}

int mmdec_flush(MmdecContext* c) {
  if (!c || !c->opened) return MMDEC_ERR(EINVAL);
  c->session.flush();
  return 0;
}

int mmdec_seek(MmdecContext* c, uint64_t offset) {
  if (!c || !c->opened) return MMDEC_ERR(EINVAL);
  return guarded(c, "mmdec_seek", [&] {
    if (c->session.seek(offset)) return 0;
    c->fail(c->session.whole() ? "mmdec_seek: an mmdec_open context needs no seek (decode any frame)"
                               : "mmdec_seek: no SEQH yet, or offset " + std::to_string(offset) +
                                     " is before the end of SEQH");
    return MMDEC_ERR(EINVAL);
  });
}

int mmdec_get_frame_delay(const MmdecContext* c) {
  if (!c || !c->opened) return MMDEC_ERR(EINVAL);
  const std::int64_t d = c->session.frame_delay();
  return d < 0 ? MMDEC_ERR(EAGAIN) : int(d);
}

int mmdec_picture_ref(MmdecPicture* dst, const MmdecPicture* src) {
  if (!dst || !src || !src->ref) return MMDEC_ERR(EINVAL);
  return mm::dec::api::add_reference(*dst, *src);
}

}  // extern "C"
