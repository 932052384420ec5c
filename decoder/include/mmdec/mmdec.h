/*
 * mmdec: the morph-map video decoder library.
 *
 * A stream (spec.md) holds keyframes (nodes) and block lists between them
 * (faces); every frame is either a node shown as it is or a view synthesised
 * from a face at an interpolation parameter t. Decoding is bit-exact: every
 * conforming decoder produces the same bytes.
 *
 * A whole stream in memory: random access.
 *
 *   MmdecSettings s;
 *   mmdec_default_settings(&s);
 *   MmdecContext *c;
 *   if (mmdec_open(&c, data, size, &s) < 0) { puts(mmdec_last_error(c)); ... }
 *   MmdecStreamInfo info;
 *   mmdec_get_info(c, &info);
 *   for (uint32_t i = 0; i < info.frame_count; i++) {
 *     MmdecPicture p;
 *     if (mmdec_decode_frame(c, i, &p) < 0) break;   // any frame, in any order
 *     ... p.data, p.stride ...
 *     mmdec_picture_unref(&p);
 *   }
 *   mmdec_close(&c);
 *
 * A stream arriving in pieces (from a network): frames in frame_index
 * order, each as soon as every chunk it needs has arrived.
 *
 *   mmdec_open_stream(&c, &s);
 *   for (;;) {
 *     size_t n = receive(buf, sizeof buf);               // 0 at the end
 *     MmdecDataProps props = {0};
 *     props.timestamp = now();
 *     int r;
 *     do {
 *       r = n ? mmdec_send_data(c, buf, n, &props) : mmdec_send_data(c, NULL, 0, NULL);
 *       if (r < 0 && r != MMDEC_ERR(EAGAIN)) { puts(mmdec_last_error(c)); break; }
 *       MmdecPicture p;
 *       int g;
 *       while ((g = mmdec_get_picture(c, &p)) == 0) {    // p.frame_index 0, 1, 2, ...
 *         show(&p);                                      // p.timestamp: its FRAM's piece
 *         mmdec_picture_unref(&p);
 *       }
 *       if (g != MMDEC_ERR(EAGAIN)) goto done;           // ENODATA: every frame shown
 *     } while (r == MMDEC_ERR(EAGAIN));                  // not taken: send it again
 *     if (r < 0) break;
 *   }
 *   done: mmdec_close(&c);
 *
 * Errors are negative errno values; mmdec_error_string() names one and
 * mmdec_last_error() says what was wrong with the stream, naming the chunk.
 * A context is used by one thread at a time; distinct contexts are
 * independent. Pictures stay valid until unreferenced, also after close.
 */
#ifndef MMDEC_MMDEC_H
#define MMDEC_MMDEC_H

#include <errno.h> /* the codes of MMDEC_ERR(): EAGAIN, ENODATA, ... */
#include <stddef.h>
#include <stdint.h>

#ifdef __cplusplus
extern "C" {
#endif

#if defined(MMDEC_BUILDING) && defined(__GNUC__)
#define MMDEC_API __attribute__((visibility("default")))
#else
#define MMDEC_API
#endif

#define MMDEC_ERR(e) (-(e))

typedef struct MmdecContext MmdecContext;

/* RGBA32: R, G, B, A per pixel (stride >= 4 * width), only for streams with
 * alpha (MmdecStreamInfo.has_alpha) when MmdecSettings.output_alpha is set.
 * Alpha is 0 or 255 (a sprite's coverage) and R = G = B = 0 where it is 0. */
typedef enum MmdecPixelFormat { MMDEC_PIXEL_RGB24 = 0, MMDEC_PIXEL_RGBA32 = 1 } MmdecPixelFormat;

typedef struct MmdecPicture {
  uint8_t* data; /* top-left pixel; rows `stride` bytes apart */
  ptrdiff_t stride;
  uint32_t width, height;
  MmdecPixelFormat format;
  uint32_t frame_index; /* UINT32_MAX for a synthesised view */
  void* ref;            /* owned by the library */
  /* The fields below were added after version 0.1.0. Programs built against
   * it have none, so only the functions added with them write them
   * (mmdec_get_picture, mmdec_picture_ref, the allocator callbacks);
   * mmdec_decode_frame, mmdec_synthesize and mmdec_picture_unref write the
   * fields above only. */
  int64_t timestamp;    /* mmdec_get_picture: the MmdecDataProps of the piece */
  void* user_data;      /* that completed the frame's FRAM chunk; else 0 */
  void* allocator_data; /* the allocator's own (MmdecPicAllocator) */
} MmdecPicture;

/*
 * Picture allocator (MmdecSettings.allocator). The library decodes into its
 * own buffer, then copies each row into the caller's; it never reads the
 * caller's buffer.
 *
 * alloc_picture(pic, cookie): the library has set pic->width, height,
 * format (MMDEC_PIXEL_RGB24, or RGBA32), frame_index, timestamp and user_data, and every
 * other field to 0. The callback sets pic->data and pic->stride, and may set
 * pic->allocator_data; it returns 0, or a negative errno value, which the
 * call that wanted the picture returns (the frame then stays next in line
 * for mmdec_get_picture). Its buffer must hold `height` rows of `stride`
 * bytes; data and stride must be multiples of 64 (MMDEC_PICTURE_ALIGNMENT),
 * stride >= 3 * width (4 * width for RGBA32). A buffer that breaks this is
 * released at once and the call fails with MMDEC_ERR(EINVAL). The library
 * writes exactly the first 3 * width (4 * width) bytes of each row, nothing
 * between rows or after the last.
 *
 * release_picture(pic, cookie): called once per picture when its last
 * reference is dropped (mmdec_picture_unref), with the fields as
 * alloc_picture left them. That may be after mmdec_close: the cookie must
 * outlive every picture.
 *
 * Both run on the thread of the API call (alloc: the call returning the
 * picture; release: the unref), never on the decoder's worker threads. Both
 * set, or both NULL: the library's own buffers (stride = 3 * width, data
 * aligned as malloc aligns, no copy).
 */
#define MMDEC_PICTURE_ALIGNMENT 64

typedef struct MmdecPicAllocator {
  void* cookie;
  int (*alloc_picture)(MmdecPicture* pic, void* cookie);
  void (*release_picture)(MmdecPicture* pic, void* cookie);
} MmdecPicAllocator;

/* Logger levels. This version logs errors only: each message
 * mmdec_last_error() takes, when it takes it. */
#define MMDEC_LOG_ERROR 0
#define MMDEC_LOG_WARNING 1

/* The layout is fixed for each data model: 72 bytes with the offsets 0, 8,
 * 16, 40, 48, 56, 60, 64 on every LP64 platform (x86-64, AArch64, ...), the
 * layout of version 0.1.0; on ILP32 (i386, ARM32, wasm32) the pointers are 4
 * bytes, so the fields after them sit at 28, 32, 36, 40, 44 instead. Pointers
 * take the platform's size in every C ABI, so one layout for both models
 * would mean fields that are not pointers, which a C API should not impose.
 * Field offsets never change between versions; new fields take reserved
 * bytes. */
typedef struct MmdecSettings {
  int n_threads;               /* 0: the library decides; results never depend on it */
  uint32_t padding0;           /* zero: where LP64 pads, so ILP32 places max_pixels at 8 too */
  uint64_t max_pixels;         /* refuse streams with larger frames; 0: only the spec's limits */
  MmdecPicAllocator allocator; /* both callbacks NULL: the library's own buffers */
  /* Called with each error message (level MMDEC_LOG_ERROR) on the thread of
   * the failing call; msg is valid during the call only. NULL: silent. */
  void* logger_cookie;
  void (*logger)(void* cookie, int level, const char* msg);
  /* Refuse streams whose frame delay (mmdec_get_frame_delay) exceeds this,
   * at the FRAM chunk that exceeds it; 0: no limit. This also bounds the
   * frames a streaming context holds before it can output them. */
  uint32_t max_frame_delay;
  /* Nonzero: pictures of a stream with alpha (a sprite, spec.md 5.8) are
   * MMDEC_PIXEL_RGBA32. 0: every picture is RGB24 (a sprite over black). */
  uint32_t output_alpha;
  uint8_t reserved[8]; /* zero; room for later fields */
} MmdecSettings;

typedef struct MmdecStreamInfo {
  uint32_t width, height;
  uint32_t frame_count;
  uint32_t frame_rate_num, frame_rate_den;
  uint32_t node_count, face_count;
  uint32_t version_major, version_minor; /* the stream's: 1.x, or 2.0 with node geometry (GEOM) */
  uint32_t has_alpha;                    /* 1: a sprite (SEQH flag alpha, version 1.2) */
  uint8_t reserved[24];
} MmdecStreamInfo;

typedef enum MmdecFrameKind { MMDEC_FRAME_NODE = 0, MMDEC_FRAME_FACE = 1 } MmdecFrameKind;

typedef struct MmdecFrameInfo {
  MmdecFrameKind kind;
  uint32_t ref_id; /* node_id or face_id */
  uint32_t t;      /* face frames: interpolation parameter in 1/65536 */
} MmdecFrameInfo;

/* What the caller attaches to a piece of stream (mmdec_send_data); the
 * library copies it and hands it back with the pictures, never interprets
 * it. Zero-initialise it (MmdecDataProps p = {0};): reserved must be 0. */
typedef struct MmdecDataProps {
  int64_t timestamp;
  void* user_data;
  uint8_t reserved[48];
} MmdecDataProps;

MMDEC_API const char* mmdec_version(void);
MMDEC_API void mmdec_default_settings(MmdecSettings* s);

/* Opens a whole stream held in memory (copied). On failure *out may still
 * hold a context whose mmdec_last_error() explains; close it either way. */
MMDEC_API int mmdec_open(MmdecContext** out, const uint8_t* data, size_t size, const MmdecSettings* s);
/* mmdec_get_info and mmdec_get_frame_info: on a streaming context,
 * MMDEC_ERR(EAGAIN) until SEQH (resp. the frame's FRAM) has arrived. */
MMDEC_API int mmdec_get_info(const MmdecContext* c, MmdecStreamInfo* info);
MMDEC_API int mmdec_get_frame_info(const MmdecContext* c, uint32_t frame_index, MmdecFrameInfo* info);

/* Decodes one frame (random access: no need to decode the ones before). On
 * a streaming context: any frame whose chunks have all arrived,
 * MMDEC_ERR(EAGAIN) for one that may still arrive; it does not change what
 * mmdec_get_picture returns. */
MMDEC_API int mmdec_decode_frame(MmdecContext* c, uint32_t frame_index, MmdecPicture* out);

/* Synthesises the view of face `face_id` at t / 65536, t in [0, 65536]
 * (streaming: as mmdec_decode_frame). */
MMDEC_API int mmdec_synthesize(MmdecContext* c, uint32_t face_id, uint32_t t, MmdecPicture* out);

/* The same at barycentric weights (t, t2) / 65536 of the face's sources 1
 * and 2, t + t2 <= 65536 (t2 = 0 for a two-source face): any view inside a
 * lattice triangle. Added in 0.3.0. */
MMDEC_API int mmdec_synthesize_at(MmdecContext* c, uint32_t face_id, uint32_t t, uint32_t t2,
                                  MmdecPicture* out);

/* A pinhole camera in spec.md 2.2's conventions: intrinsics in pixels of
 * the stream's frame size, and the 3x4 camera-to-world matrix, row-major,
 * OpenGL axes (the camera looks down -z; a rotation and a translation). */
typedef struct MmdecCamera {
  double fx, fy, cx, cy;
  double cam_to_world[12];
} MmdecCamera;

/* Where mmdec_synthesize_camera placed a camera: the face, its weights, and
 * the distance from the camera's centre to the face's nearest point (0
 * inside an arc's segment or a lattice triangle), in the cameras' units. */
typedef struct MmdecViewPlace {
  uint32_t face_id, t, t2, reserved;
  double distance;
} MmdecViewPlace;

/* The view of any camera (docs/api.md): the face whose nodes' centres come
 * nearest the camera's centre, at the weights of that nearest point (a
 * camera outside every face is served from the nearest point of the
 * nearest face), with each source's projective params computed for the
 * camera itself from the nodes' cameras (motion models 1 and 2; the
 * paper's trajectories move by the weights alone). Floating point chooses
 * the params; the view is then decoded exactly. `place` may be NULL.
 * MMDEC_ERR(EINVAL) for a camera that is not finite or not rigid,
 * MMDEC_ERR(EBADMSG) when no face can serve it. Added in 0.3.0. */
MMDEC_API int mmdec_synthesize_camera(MmdecContext* c, const MmdecCamera* camera, MmdecPicture* out,
                                      MmdecViewPlace* place);

/* Motion extent: the longest path, in pixels, that any block of face
 * `face_id` travels while its view goes from t0 / 65536 to t1 / 65536 (as
 * mmdec_synthesize places the blocks, measured at a few instants between),
 * into *pixels. For a player's motion blur (how many instants a frame's
 * exposure needs) or a renderer's sampling rate; it decodes no keyframe.
 * MMDEC_ERR(EBADMSG) for a face that is not in the stream or t > 65536
 * (streaming: as mmdec_synthesize). */
MMDEC_API int mmdec_motion_extent(MmdecContext* c, uint32_t face_id, uint32_t t0, uint32_t t1,
                                  double* pixels);

/*
 * Streaming. mmdec_open_stream opens an empty context; the stream is then
 * sent in pieces of any size (a piece may end anywhere, even inside a
 * chunk) and validated as it arrives, with the checks and the messages of
 * mmdec_open, chunk by chunk: an invalid chunk fails the mmdec_send_data
 * that completes it (naming it in mmdec_last_error()). Errors are final:
 * every later send returns MMDEC_ERR(EBADMSG), mmdec_get_picture the
 * pictures that were ready, then MMDEC_ERR(EBADMSG). One check differs:
 * mmdec_open refuses a SEQH whose frame_count cannot fit in the stream's
 * size (33 bytes a frame); a streaming context does not know the size and
 * finds such a stream wrong later (a missing frame record or a truncation).
 * Its tables grow only with the records that arrive, never with the
 * header's counts; max_pixels is checked on SEQH, before any picture.
 * The context keeps the NODE, FACE and PTCH chunks it has received (any
 * later frame may need them) until mmdec_flush, mmdec_seek or close.
 */
MMDEC_API int mmdec_open_stream(MmdecContext** out, const MmdecSettings* s);

/* Copies `size` bytes of the stream in (a pointer to them need not outlive
 * the call). `props` (NULL: zeros) go with the frames whose FRAM chunk the
 * piece completes. MMDEC_ERR(EAGAIN), nothing taken: a picture is ready;
 * get it (mmdec_get_picture until EAGAIN) and send the piece again. So a
 * context holds no more ready pictures than one piece completes, and, with
 * max_frame_delay, no more waiting ones than that (pictures are decoded when
 * asked for: waiting costs a frame record, not its pixels).
 * mmdec_send_data(c, NULL, 0, NULL) marks the end of the stream: it returns
 * 0, or MMDEC_ERR(EBADMSG) if the stream ended early or is incomplete, with
 * mmdec_open's message (e.g. "stream is truncated: it does not end with a
 * SEND chunk"). Data after it is MMDEC_ERR(EINVAL). */
MMDEC_API int mmdec_send_data(MmdecContext* c, const uint8_t* data, size_t size, const MmdecDataProps* props);

/* The next frame in frame_index order (0, 1, 2, ..., from the seek point
 * after mmdec_seek), as soon as its FRAM chunk and the NODE, FACE and PTCH
 * chunks it needs have arrived whole. MMDEC_ERR(EAGAIN): it has not;
 * MMDEC_ERR(ENODATA): after the end of the stream, every frame has been
 * returned; MMDEC_ERR(EBADMSG): the stream failed (see above) or this frame
 * cannot be decoded (which ends the stream: mmdec_seek to go on). On an
 * mmdec_open context: frames 0, 1, 2, ..., then ENODATA. */
MMDEC_API int mmdec_get_picture(MmdecContext* c, MmdecPicture* out);

/*
 * Seeking. An mmdec_open context needs none: mmdec_decode_frame is random
 * access. A streaming context:
 *   mmdec_flush(c): forgets the stream (data, pictures not yet returned,
 *     records, SEQH, a failure); the next byte sent is the stream's first.
 *     (On an mmdec_open context it does nothing.)
 *   mmdec_seek(c, offset): the same, but keeps SEQH: the next byte sent is
 *     the chunk at stream offset `offset`, a chunk boundary after SEQH; the
 *     records before it are forgotten, so the data sent must carry every
 *     NODE and FACE the frames after it name (else the FRAM fails). Output
 *     resumes at the first FRAM that arrives; frames of lower index that
 *     arrive later are dropped. The end-of-stream checks that need the whole
 *     stream (every frame has a record, INDX) are not made. MMDEC_ERR(EINVAL)
 *     if SEQH has not arrived, `offset` is before its end, or c is an
 *     mmdec_open context.
 * Offsets come from the INDX chunk (spec.md 3.8): a player that can read the
 * file's end (e.g. HTTP ranges) reads the 20-byte SEND chunk, whose payload
 * is the INDX offset, then INDX, whose entries give each record's type, id
 * and offset. To show frame F, seek to a NODE entry before F's FRAM entry
 * such that the NODEs and the FACE F needs come after it; in the reference
 * encoder's streams (NODE a, FRAM a, NODE b, FRAM b, FACE a-b, the FRAMs
 * between a and b, NODE c, ...) that is the second NODE entry before F's
 * FRAM entry, or the one just before it when F is a node frame; then skip the
 * pictures before F. Pictures already returned stay valid.
 */
MMDEC_API int mmdec_flush(MmdecContext* c);
MMDEC_API int mmdec_seek(MmdecContext* c, uint64_t offset);

/* The frame delay: the largest number of frames whose FRAM chunk can have
 * arrived while they cannot be output yet (a frame before them, or a chunk
 * they need, has not arrived); a player buffers at most that many. It is the
 * stream's exact value on an mmdec_open context and on a streaming context
 * once the whole stream has been sent (at most 1 for the reference
 * encoder's streams: each keyframe's FRAM comes before the in-betweens that
 * end at it).
 * Before that, an upper bound: frame_count (records may come in any order),
 * or max_frame_delay if set and lower. MMDEC_ERR(EAGAIN) before SEQH. */
MMDEC_API int mmdec_get_frame_delay(const MmdecContext* c);

/* Adds a reference: *dst becomes a copy of *src, valid until its own unref. */
MMDEC_API int mmdec_picture_ref(MmdecPicture* dst, const MmdecPicture* src);
MMDEC_API void mmdec_picture_unref(MmdecPicture* p);
MMDEC_API const char* mmdec_last_error(const MmdecContext* c);
MMDEC_API const char* mmdec_error_string(int error);
MMDEC_API void mmdec_close(MmdecContext** c);

#ifdef __cplusplus
}
#endif

#endif /* MMDEC_MMDEC_H */
