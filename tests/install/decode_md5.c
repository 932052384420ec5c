/*
 * A C99 program that uses the installed decoder library the way a player
 * would: only <mmdec/mmdec.h>. It decodes every frame of a stream and prints
 * "<md5>  <frame>" lines, the format of conformance/md5/NAME.md5 (the MD5 of
 * each frame's RGB bytes, rows top to bottom, no padding; R, G, B, A for a
 * stream with alpha, asked for with output_alpha).
 *
 *   decode_md5 STREAM     MD5 lines on stdout; on a bad stream, the
 *                         library's error on stderr and exit status 1
 *   decode_md5 --version  mmdec_version()
 */
#include <mmdec/mmdec.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

/* MD5 (RFC 1321). */
typedef struct Md5 {
  uint32_t h[4];
  uint64_t length;
  unsigned char block[64];
  size_t used;
} Md5;

static uint32_t rotl(uint32_t x, unsigned c) {
  return (x << c) | (x >> (32 - c));
}

static void md5_block(Md5* m, const unsigned char* p) {
  static const uint32_t k[64] = {
      0xd76aa478, 0xe8c7b756, 0x242070db, 0xc1bdceee, 0xf57c0faf, 0x4787c62a, 0xa8304613, 0xfd469501,
      0x698098d8, 0x8b44f7af, 0xffff5bb1, 0x895cd7be, 0x6b901122, 0xfd987193, 0xa679438e, 0x49b40821,
      0xf61e2562, 0xc040b340, 0x265e5a51, 0xe9b6c7aa, 0xd62f105d, 0x02441453, 0xd8a1e681, 0xe7d3fbc8,
      0x21e1cde6, 0xc33707d6, 0xf4d50d87, 0x455a14ed, 0xa9e3e905, 0xfcefa3f8, 0x676f02d9, 0x8d2a4c8a,
      0xfffa3942, 0x8771f681, 0x6d9d6122, 0xfde5380c, 0xa4beea44, 0x4bdecfa9, 0xf6bb4b60, 0xbebfbc70,
      0x289b7ec6, 0xeaa127fa, 0xd4ef3085, 0x04881d05, 0xd9d4d039, 0xe6db99e5, 0x1fa27cf8, 0xc4ac5665,
      0xf4292244, 0x432aff97, 0xab9423a7, 0xfc93a039, 0x655b59c3, 0x8f0ccc92, 0xffeff47d, 0x85845dd1,
      0x6fa87e4f, 0xfe2ce6e0, 0xa3014314, 0x4e0811a1, 0xf7537e82, 0xbd3af235, 0x2ad7d2bb, 0xeb86d391};
  static const unsigned r[64] = {7, 12, 17, 22, 7, 12, 17, 22, 7, 12, 17, 22, 7, 12, 17, 22,
                                 5, 9,  14, 20, 5, 9,  14, 20, 5, 9,  14, 20, 5, 9,  14, 20,
                                 4, 11, 16, 23, 4, 11, 16, 23, 4, 11, 16, 23, 4, 11, 16, 23,
                                 6, 10, 15, 21, 6, 10, 15, 21, 6, 10, 15, 21, 6, 10, 15, 21};
  uint32_t w[16], a = m->h[0], b = m->h[1], c = m->h[2], d = m->h[3];
  unsigned i;
  for (i = 0; i < 16; i++)
    w[i] = (uint32_t)p[4 * i] | (uint32_t)p[4 * i + 1] << 8 | (uint32_t)p[4 * i + 2] << 16 |
           (uint32_t)p[4 * i + 3] << 24;
  for (i = 0; i < 64; i++) {
    uint32_t f, t;
    unsigned g;
    if (i < 16) {
      f = (b & c) | (~b & d);
      g = i;
    } else if (i < 32) {
      f = (d & b) | (~d & c);
      g = (5 * i + 1) % 16;
    } else if (i < 48) {
      f = b ^ c ^ d;
      g = (3 * i + 5) % 16;
    } else {
      f = c ^ (b | ~d);
      g = (7 * i) % 16;
    }
    t = d;
    d = c;
    c = b;
    b = b + rotl(a + f + k[i] + w[g], r[i]);
    a = t;
  }
  m->h[0] += a;
  m->h[1] += b;
  m->h[2] += c;
  m->h[3] += d;
}

static void md5_init(Md5* m) {
  m->h[0] = 0x67452301;
  m->h[1] = 0xefcdab89;
  m->h[2] = 0x98badcfe;
  m->h[3] = 0x10325476;
  m->length = 0;
  m->used = 0;
}

static void md5_update(Md5* m, const unsigned char* p, size_t n) {
  m->length += n;
  while (n > 0) {
    size_t take = 64 - m->used;
    if (take > n) take = n;
    memcpy(m->block + m->used, p, take);
    m->used += take;
    p += take;
    n -= take;
    if (m->used == 64) {
      md5_block(m, m->block);
      m->used = 0;
    }
  }
}

static void md5_hex(Md5* m, char out[33]) {
  static const unsigned char pad[64] = {0x80};
  unsigned char bits[8];
  uint64_t length = m->length * 8;
  unsigned i;
  for (i = 0; i < 8; i++) bits[i] = (unsigned char)(length >> (8 * i));
  md5_update(m, pad, m->used < 56 ? 56 - m->used : 120 - m->used);
  md5_update(m, bits, 8);
  for (i = 0; i < 16; i++) sprintf(out + 2 * i, "%02x", (unsigned)(m->h[i / 4] >> (8 * (i % 4))) & 0xffu);
}

static unsigned char* read_file(const char* path, size_t* size) {
  FILE* f = fopen(path, "rb");
  unsigned char* data = NULL;
  size_t capacity = 0;
  *size = 0;
  if (!f) return NULL;
  for (;;) {
    size_t n;
    if (*size == capacity) {
      unsigned char* bigger = realloc(data, capacity ? 2 * capacity : 65536);
      if (!bigger) break;
      data = bigger;
      capacity = capacity ? 2 * capacity : 65536;
    }
    n = fread(data + *size, 1, capacity - *size, f);
    *size += n;
    if (n == 0) {
      if (ferror(f)) break;
      fclose(f);
      return data;
    }
  }
  free(data);
  fclose(f);
  return NULL;
}

int main(int argc, char** argv) {
  MmdecSettings settings;
  MmdecContext* ctx = NULL;
  MmdecStreamInfo info;
  unsigned char* data;
  size_t size;
  uint32_t i;
  int r;
  if (argc != 2) {
    fprintf(stderr, "usage: decode_md5 STREAM | --version\n");
    return 2;
  }
  if (strcmp(argv[1], "--version") == 0) {
    printf("%s\n", mmdec_version());
    return 0;
  }
  data = read_file(argv[1], &size);
  if (!data) {
    fprintf(stderr, "decode_md5: %s: cannot read\n", argv[1]);
    return 1;
  }
  mmdec_default_settings(&settings);
  settings.output_alpha = 1; /* sprites: RGBA pictures, as their MD5s are */
  r = mmdec_open(&ctx, data, size, &settings);
  free(data); /* the library keeps its own copy */
  if (r < 0) {
    fprintf(stderr, "%s\n", ctx ? mmdec_last_error(ctx) : mmdec_error_string(r));
    mmdec_close(&ctx);
    return 1;
  }
  mmdec_get_info(ctx, &info);
  for (i = 0; i < info.frame_count; i++) {
    MmdecPicture pic;
    Md5 md5;
    char hex[33];
    uint32_t y;
    r = mmdec_decode_frame(ctx, i, &pic);
    if (r < 0) {
      fprintf(stderr, "frame %u: %s (%s)\n", (unsigned)i, mmdec_last_error(ctx), mmdec_error_string(r));
      mmdec_close(&ctx);
      return 1;
    }
    if (pic.format != (info.has_alpha ? MMDEC_PIXEL_RGBA32 : MMDEC_PIXEL_RGB24) || pic.width != info.width ||
        pic.height != info.height) {
      fprintf(stderr, "frame %u: unexpected picture format or size\n", (unsigned)i);
      mmdec_picture_unref(&pic);
      mmdec_close(&ctx);
      return 1;
    }
    md5_init(&md5);
    for (y = 0; y < pic.height; y++)
      md5_update(&md5, pic.data + (ptrdiff_t)y * pic.stride, (size_t)pic.width * (info.has_alpha ? 4 : 3));
    md5_hex(&md5, hex);
    printf("%s  %u\n", hex, (unsigned)i);
    mmdec_picture_unref(&pic);
  }
  mmdec_close(&ctx);
  return 0;
}
