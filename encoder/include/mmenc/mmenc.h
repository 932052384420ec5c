/*
 * mmenc: the morph-map video encoder as a C library (libmmenc.so).
 *
 * A whole sequence in memory in, one stream (spec.md) out: colour, planar
 * depth and the camera of every frame, as a renderer produces them. The
 * settings default to those of the mmenc program (tools/mmenc.cpp): the
 * same input and settings give the same bytes.
 *
 *   MmencSettings s;
 *   mmenc_default_settings(&s);
 *   s.quality = 90;
 *   uint8_t *stream;
 *   size_t size;
 *   char error[256];
 *   if (mmenc_encode(&s, w, h, n, rgb, depth, cameras, &stream, &size, error, sizeof error) < 0)
 *     puts(error);
 *   else {
 *     fwrite(stream, 1, size, f);
 *     mmenc_free(stream);
 *   }
 *
 * Errors are negative errno values (MMENC_ERR(EINVAL): the input or the
 * settings are wrong; MMENC_ERR(ENOMEM); MMENC_ERR(EIO): the encoder
 * failed), with a message in the caller's buffer; mmenc_error_string()
 * names a code. The library never aborts on bad input. Calls are
 * independent: any number may run at once on distinct threads.
 */
#ifndef MMENC_MMENC_H
#define MMENC_MMENC_H

#include <errno.h> /* the codes of MMENC_ERR(): EINVAL, ENOMEM, EIO */
#include <stddef.h>
#include <stdint.h>

#ifdef __cplusplus
extern "C" {
#endif

#if defined(MMENC_BUILDING) && defined(__GNUC__)
#define MMENC_API __attribute__((visibility("default")))
#else
#define MMENC_API
#endif

#define MMENC_ERR(e) (-(e))

/* Keyframe placement (MmencSettings.keyint): a positive N places one every
 * N frames (and at the last); MMENC_KEYINT_AUTO places them where the
 * in-betweens would otherwise fall below psnr_target (mmenc --keyint auto,
 * the default), MMENC_KEYINT_RD by rate and distortion (--keyint rd). */
#define MMENC_KEYINT_AUTO 0
#define MMENC_KEYINT_RD (-1)

/* Fill with mmenc_default_settings(), then change fields. `size` is
 * sizeof(MmencSettings) of the caller's header: later versions append
 * fields and read only the ones a caller's size covers. Every field is 4 or
 * 8 bytes and naturally aligned, so the layout is the same on every data
 * model: 64 bytes, offsets 0, 4, 8, 12, 16, 24, 32, 36, 40, 44, 48, 52. */
typedef struct MmencSettings {
  uint32_t size;      /* sizeof(MmencSettings) */
  int32_t quality;    /* lossy keyframes: 0 (worst) .. 100 (best), AV1 intra (--quality 80) */
  int32_t keyint;     /* N > 0, MMENC_KEYINT_AUTO or MMENC_KEYINT_RD (--keyint auto) */
  uint32_t lossless;  /* nonzero: lossless keyframes (--lossless; quality is then not used) */
  double threshold;   /* quadtree threshold, px, > 0 (--threshold 1) */
  double psnr_target; /* MMENC_KEYINT_AUTO: worst in-between PSNR to keep, dB (--psnr-target 35) */
  int32_t max_keyint; /* MMENC_KEYINT_AUTO / RD: the longest arc, frames, >= 1 (--max-keyint 64) */
  int32_t speed;      /* AV1 cpu-used 0..9 (--speed 6) */
  uint32_t fps_num;   /* frame rate fps_num / fps_den, both > 0 (--fps 30) */
  uint32_t fps_den;
  uint32_t hole_patches; /* nonzero: send hole pixels (--patches) */
  uint32_t reserved[3];  /* zero */
} MmencSettings;

/* One frame's camera (spec.md 2.2): pinhole fx, fy, cx, cy in pixels (the
 * principal point in continuous image coordinates: (0, 0) is the top-left
 * corner of the top-left pixel), and the rigid pose cam_to_world, row-major,
 * the top three rows of the 4x4 matrix (the bottom row is 0, 0, 0, 1), in
 * OpenGL axes: +X right, +Y up, the camera looks down -Z. */
typedef struct MmencCamera {
  double fx, fy, cx, cy;
  double cam_to_world[12];
} MmencCamera;

MMENC_API const char* mmenc_version(void);
MMENC_API void mmenc_default_settings(MmencSettings* s);

/*
 * Encodes frame_count frames of width x height (each at most 16384) into
 * one stream. rgb[i]: frame i's pixels, R, G, B, rows top to bottom, no
 * padding (3 * width * height bytes). depth[i]: its planar depth (spec.md
 * 2.3), width * height floats in the units of the camera translation,
 * > 0 and finite, or +inf for background (sky). cameras[i]: its camera.
 * The arrays are read during the call only.
 *
 * On success returns 0 and stores a buffer of *out_size bytes in
 * *out_bytes, to be released with mmenc_free(). On failure returns a
 * negative code, sets *out_bytes = NULL and *out_size = 0 (when those
 * pointers are not NULL) and writes a message, NUL-terminated and cut to
 * error_size bytes, into `error` (may be NULL when error_size is 0).
 * s NULL: the defaults.
 */
MMENC_API int mmenc_encode(const MmencSettings* s, uint32_t width, uint32_t height, uint32_t frame_count,
                           const uint8_t* const* rgb, const float* const* depth, const MmencCamera* cameras,
                           uint8_t** out_bytes, size_t* out_size, char* error, size_t error_size);

MMENC_API void mmenc_free(uint8_t* bytes);
MMENC_API const char* mmenc_error_string(int error);

#ifdef __cplusplus
}
#endif

#endif /* MMENC_MMENC_H */
