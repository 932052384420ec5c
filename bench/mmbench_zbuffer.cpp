#include "mmbench_zbuffer.h"

#include "mm/encoder/reference.h"
#include "mmbench_timing.h"

namespace mm::bench {

Measurement measure_zbuffer(const testing::MuseumArc& arc, const std::string& path,
                            const std::vector<std::uint32_t>& t, int reps, double floor_ms) {
  enc::MorphMap ab, ba;
  enc::morph_maps(arc.a(), arc.b(), ab, ba);
  const RgbImage& a = arc.frames.front().color;
  const RgbImage& b = arc.frames.back().color;

  Measurement m;
  m.method = "zbuffer";
  m.path = path;
  m.width = a.width;
  m.height = a.height;
  m.threads = 1;
  m.floor_ms = floor_ms;
  const auto t0 = Clock::now();
  for (std::size_t k = 0; k < t.size(); ++k)
    m.error.add(enc::zbuffer_warp(a, ab, b, ba, t[k]).image, arc.frames[k + 1].color);
  const Timing timing = median_timing(reps_within(ms_since(t0), reps), [&] {
    for (std::uint32_t tk : t) enc::zbuffer_warp(a, ab, b, ba, tk);
  });
  m.decode_ms = timing.wall_ms / double(t.size());
  m.cpu_ms = timing.cpu_ms / double(t.size());
  return m;
}

}  // namespace mm::bench
