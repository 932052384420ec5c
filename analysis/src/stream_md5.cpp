#include "mm/analysis/stream_md5.h"

#include "mm/analysis/md5.h"

namespace mm::analysis {

std::string picture_md5(const MmdecPicture& p) {
  const std::size_t bytes_per_pixel = p.format == MMDEC_PIXEL_RGBA32 ? 4 : 3;
  return md5_of_rows(p.data, p.stride, std::size_t(p.width) * bytes_per_pixel, p.height);
}

std::string md5_line(const std::string& md5, std::uint32_t frame) {
  return md5 + "  " + std::to_string(frame) + "\n";
}

std::string for_each_frame(const std::uint8_t* data, std::size_t size, const MmdecSettings& settings,
                           const std::function<void(std::uint32_t index, const MmdecPicture&)>& frame) {
  MmdecContext* ctx = nullptr;
  std::string error;
  if (const int r = mmdec_open(&ctx, data, size, &settings); r < 0) {
    error = ctx ? mmdec_last_error(ctx) : mmdec_error_string(r);
    mmdec_close(&ctx);
    return error;
  }
  MmdecStreamInfo info;
  mmdec_get_info(ctx, &info);
  for (std::uint32_t i = 0; i < info.frame_count; ++i) {
    MmdecPicture p;
    if (mmdec_decode_frame(ctx, i, &p) < 0) {
      error = mmdec_last_error(ctx);
      break;
    }
    frame(i, p);
    mmdec_picture_unref(&p);
  }
  mmdec_close(&ctx);
  return error;
}

std::string stream_md5_lines(const std::uint8_t* data, std::size_t size, int threads, std::string& error) {
  MmdecSettings settings;
  mmdec_default_settings(&settings);
  settings.n_threads = threads;
  settings.output_alpha = 1;
  std::string lines;
  error = for_each_frame(data, size, settings, [&](std::uint32_t i, const MmdecPicture& p) {
    lines += md5_line(picture_md5(p), i);
  });
  return lines;
}

}  // namespace mm::analysis
