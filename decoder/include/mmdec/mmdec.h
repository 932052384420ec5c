/*
 * mmdec: the morph-map video decoder library.
 *
 * A stream (spec.md) holds keyframes (nodes) and block lists between them
 * (faces); every frame is either a node shown as it is or a view synthesised
 * from a face at an interpolation parameter t. Decoding is bit-exact: every
 * conforming decoder produces the same bytes.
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
 * Errors are negative errno values; mmdec_error_string() names one and
 * mmdec_last_error() says what was wrong with the stream, naming the chunk.
 * A context is used by one thread at a time; distinct contexts are
 * independent. Pictures stay valid until unreferenced, also after close.
 */
#ifndef MMDEC_MMDEC_H
#define MMDEC_MMDEC_H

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

typedef struct MmdecSettings {
  int n_threads;        /* 0: the library decides; results never depend on it */
  uint64_t max_pixels;  /* refuse streams with larger frames; 0: only the spec's limits */
  uint8_t reserved[56]; /* zero; room for later fields without breaking the ABI */
} MmdecSettings;

typedef struct MmdecStreamInfo {
  uint32_t width, height;
  uint32_t frame_count;
  uint32_t frame_rate_num, frame_rate_den;
  uint32_t node_count, face_count;
  uint32_t version_major, version_minor;
  uint8_t reserved[28];
} MmdecStreamInfo;

typedef enum MmdecFrameKind { MMDEC_FRAME_NODE = 0, MMDEC_FRAME_FACE = 1 } MmdecFrameKind;

typedef struct MmdecFrameInfo {
  MmdecFrameKind kind;
  uint32_t ref_id; /* node_id or face_id */
  uint32_t t;      /* face frames: interpolation parameter in 1/65536 */
} MmdecFrameInfo;

typedef enum MmdecPixelFormat { MMDEC_PIXEL_RGB24 = 0 } MmdecPixelFormat;

typedef struct MmdecPicture {
  uint8_t* data; /* top-left pixel; rows `stride` bytes apart */
  ptrdiff_t stride;
  uint32_t width, height;
  MmdecPixelFormat format;
  uint32_t frame_index; /* UINT32_MAX for a synthesised view */
  void* ref;            /* owned by the library */
} MmdecPicture;

MMDEC_API const char* mmdec_version(void);
MMDEC_API void mmdec_default_settings(MmdecSettings* s);

/* Opens a whole stream held in memory (copied). On failure *out may still
 * hold a context whose mmdec_last_error() explains; close it either way. */
MMDEC_API int mmdec_open(MmdecContext** out, const uint8_t* data, size_t size, const MmdecSettings* s);
MMDEC_API int mmdec_get_info(const MmdecContext* c, MmdecStreamInfo* info);
MMDEC_API int mmdec_get_frame_info(const MmdecContext* c, uint32_t frame_index, MmdecFrameInfo* info);

/* Decodes one frame (random access: no need to decode the ones before). */
MMDEC_API int mmdec_decode_frame(MmdecContext* c, uint32_t frame_index, MmdecPicture* out);

/* Synthesises the view of face `face_id` at t / 65536, t in [0, 65536]. */
MMDEC_API int mmdec_synthesize(MmdecContext* c, uint32_t face_id, uint32_t t, MmdecPicture* out);

MMDEC_API void mmdec_picture_unref(MmdecPicture* p);
MMDEC_API const char* mmdec_last_error(const MmdecContext* c);
MMDEC_API const char* mmdec_error_string(int error);
MMDEC_API void mmdec_close(MmdecContext** c);

#ifdef __cplusplus
}
#endif

#endif /* MMDEC_MMDEC_H */
