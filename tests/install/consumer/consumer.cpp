// A C++ program built with CMake against the installed package
// (find_package(mmdec), target mmdec::mmdec or mmdec::mmdec_static). It
// decodes every frame of a stream with two decoder threads and writes the
// frames' RGB bytes, one after the other, to OUT; on stdout "W H N".
#include <mmdec/mmdec.h>

#include <cstdio>
#include <fstream>
#include <iterator>
#include <memory>
#include <vector>

namespace {
struct Close {
  void operator()(MmdecContext* c) const { mmdec_close(&c); }
};
}  // namespace

int main(int argc, char** argv) {
  if (argc != 3) {
    std::fprintf(stderr, "usage: consumer STREAM OUT.rgb\n");
    return 2;
  }
  std::ifstream in(argv[1], std::ios::binary);
  if (!in) {
    std::fprintf(stderr, "consumer: %s: cannot open\n", argv[1]);
    return 1;
  }
  const std::vector<std::uint8_t> bytes((std::istreambuf_iterator<char>(in)),
                                        std::istreambuf_iterator<char>());
  if (in.bad()) {
    std::fprintf(stderr, "consumer: %s: read error\n", argv[1]);
    return 1;
  }
  MmdecSettings settings;
  mmdec_default_settings(&settings);
  settings.n_threads = 2;  // the output never depends on it
  MmdecContext* raw = nullptr;
  const int r = mmdec_open(&raw, bytes.data(), bytes.size(), &settings);
  const std::unique_ptr<MmdecContext, Close> ctx(raw);
  if (r < 0) {
    std::fprintf(stderr, "consumer: %s: %s\n", argv[1], raw ? mmdec_last_error(raw) : mmdec_error_string(r));
    return 1;
  }
  MmdecStreamInfo info;
  mmdec_get_info(ctx.get(), &info);
  std::ofstream out(argv[2], std::ios::binary);
  for (std::uint32_t i = 0; i < info.frame_count; ++i) {
    MmdecPicture pic;
    if (mmdec_decode_frame(ctx.get(), i, &pic) < 0) {
      std::fprintf(stderr, "consumer: frame %u: %s\n", i, mmdec_last_error(ctx.get()));
      return 1;
    }
    for (std::uint32_t y = 0; y < pic.height; ++y)
      out.write(reinterpret_cast<const char*>(pic.data + std::ptrdiff_t(y) * pic.stride),
                std::streamsize(pic.width) * 3);
    mmdec_picture_unref(&pic);
  }
  if (!out.flush()) {
    std::fprintf(stderr, "consumer: %s: write error\n", argv[2]);
    return 1;
  }
  std::printf("%u %u %u\n", info.width, info.height, info.frame_count);
  return 0;
}
