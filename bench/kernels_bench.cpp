// The decoder's hot kernels in isolation, on synthetic 1280x720 inputs
// (Google Benchmark): drawing blocks into a layer (nearest and bilinear, by
// block size, to show the per-block overhead), the merge of two layers
// (Canvas::resolve) and the hole fill by share of holes. Items are frame
// pixels, so every rate reads as pixels per second.
//   mm_kernels_bench [--benchmark_filter=...] [--benchmark_repetitions=N]
#include <benchmark/benchmark.h>

#include <cstdint>
#include <random>
#include <vector>

#include "mm/core/block_mover.h"
#include "mm/core/canvas.h"
#include "mm/core/hole_fill.h"

namespace {

constexpr int kWidth = 1280, kHeight = 720;
constexpr std::int64_t kPixels = std::int64_t(kWidth) * kHeight;

mm::RgbImage noise_image(unsigned seed) {
  mm::RgbImage img(kWidth, kHeight);
  std::mt19937 rng(seed);
  for (auto& p : img.pixels) p = std::uint8_t(rng());
  return img;
}

// Source 0 tiled by blocks of side 2^log2, each moved by about (3.3, -2.2)
// px at t = 1/2: a fraction in both axes, so bilinear drawing resamples
// every block (whole-pixel blocks would take the nearest path).
mm::bs::Face tiled_face(int log2) {
  mm::bs::Face face;
  const int size = 1 << log2;
  int i = 0;
  for (int y = 0; y < kHeight; y += size)
    for (int x = 0; x < kWidth; x += size, ++i) {
      mm::bs::Block b;
      b.x = std::uint16_t(x);
      b.y = std::uint16_t(y);
      b.size_log2 = std::uint8_t(log2);
      b.source = 0;
      b.linear_x = 106 + 2 * (i % 3);
      b.linear_y = -70 - 2 * (i % 2);
      b.disparity = std::uint16_t(1000 + i % 7);
      face.blocks.push_back(b);
    }
  return face;
}

void move_blocks_bench(benchmark::State& state, mm::core::Resampling resampling) {
  int log2 = 0;
  while ((2 << log2) <= state.range(0)) ++log2;  // the block side's log2
  const mm::bs::Face face = tiled_face(log2);
  const mm::RgbImage src = noise_image(1);
  const mm::RgbImage* sources[1] = {&src};
  const mm::core::FrameParams params = mm::core::arc_params(1u << 15);
  mm::core::Canvas canvas;
  canvas.reset(kWidth, kHeight, 1);
  for (auto _ : state) {
    mm::core::move_blocks(face, sources, params, resampling, canvas, 0);
    benchmark::DoNotOptimize(canvas.layer(0).rgb.data());
    benchmark::ClobberMemory();
  }
  state.SetItemsProcessed(state.iterations() * kPixels);
  state.SetBytesProcessed(state.iterations() * kPixels * 3);
  state.counters["blocks"] = double(face.blocks.size());
  state.counters["blocks/s"] =
      benchmark::Counter(double(face.blocks.size()), benchmark::Counter::kIsIterationInvariantRate);
}

void BM_move_blocks_nearest(benchmark::State& state) {
  move_blocks_bench(state, mm::core::Resampling::nearest);
}
void BM_move_blocks_bilinear(benchmark::State& state) {
  move_blocks_bench(state, mm::core::Resampling::bilinear);
}
BENCHMARK(BM_move_blocks_nearest)->ArgName("block")->Arg(2)->Arg(8)->Arg(32)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_move_blocks_bilinear)->ArgName("block")->Arg(2)->Arg(8)->Arg(32)->Unit(benchmark::kMillisecond);

// Two layers, each covering about 90% of the frame in 8 x 8 patches, with
// two surfaces: where both cover, they blend (same surface) or the nearer
// wins, as in a decoded arc.
void two_layers(mm::core::Canvas& canvas) {
  canvas.reset(kWidth, kHeight, 2);
  std::mt19937 rng(7);
  const mm::RgbImage src[2] = {noise_image(2), noise_image(3)};
  for (int s = 0; s < 2; ++s)
    for (int y0 = 0; y0 < kHeight; y0 += 8)
      for (int x0 = 0; x0 < kWidth; x0 += 8) {
        if (rng() % 10 == 0) continue;
        const std::uint16_t label = rng() % 4 ? 2000 : 4000;
        for (int y = y0; y < y0 + 8; ++y) canvas.put_run(s, x0, y, 8, src[s].at(x0, y), label);
      }
}

void BM_resolve_two_layers(benchmark::State& state) {
  mm::core::Canvas canvas;
  two_layers(canvas);
  const std::uint32_t weights[3] = {128, 128, 0};
  mm::RgbImage out;
  for (auto _ : state) {
    benchmark::DoNotOptimize(canvas.resolve(weights, out));
    benchmark::ClobberMemory();
  }
  state.SetItemsProcessed(state.iterations() * kPixels);
  state.SetBytesProcessed(state.iterations() * kPixels * 3);
}
BENCHMARK(BM_resolve_two_layers)->Unit(benchmark::kMillisecond);

// The per-frame clear of both layers' coverage, which synthesize does
// before drawing.
void BM_canvas_reset(benchmark::State& state) {
  mm::core::Canvas canvas;
  canvas.reset(kWidth, kHeight, 2);
  for (auto _ : state) {
    canvas.reset(kWidth, kHeight, 2);
    benchmark::ClobberMemory();
  }
  state.SetItemsProcessed(state.iterations() * kPixels);
}
BENCHMARK(BM_canvas_reset)->Unit(benchmark::kMillisecond);

// A frame with `share` percent of its pixels uncovered, as holes of 1 to 16
// px squares at random places (cracks and small disocclusions), the rest on
// two surfaces. The fill changes its input, so each run starts from a copy
// made outside the timing.
void BM_fill_holes(benchmark::State& state) {
  const double share = double(state.range(0)) / 100.0;
  const mm::RgbImage image0 = noise_image(4);
  std::vector<std::uint8_t> coverage0(std::size_t(kPixels), 1);
  std::vector<std::uint16_t> labels0(static_cast<std::size_t>(kPixels));
  std::mt19937 rng(5);
  for (auto& l : labels0) l = rng() % 4 ? 2000 : 4000;
  std::size_t holes = 0;
  while (double(holes) < share * double(kPixels)) {
    const int side = 1 + int(rng() % 16), x0 = int(rng() % (kWidth - side)),
              y0 = int(rng() % (kHeight - side));
    for (int y = y0; y < y0 + side; ++y)
      for (int x = x0; x < x0 + side; ++x) {
        const std::size_t i = std::size_t(y) * kWidth + std::size_t(x);
        holes += coverage0[i];
        coverage0[i] = 0;
        labels0[i] = 0;
      }
  }
  mm::RgbImage image;
  std::vector<std::uint8_t> coverage;
  std::vector<std::uint16_t> labels;
  mm::core::FillScratch scratch;
  for (auto _ : state) {
    state.PauseTiming();
    image = image0;
    coverage = coverage0;
    labels = labels0;
    state.ResumeTiming();
    benchmark::DoNotOptimize(mm::core::fill_holes(image, coverage, labels, scratch));
    benchmark::ClobberMemory();
  }
  state.SetItemsProcessed(state.iterations() * kPixels);
  state.counters["holes/s"] =
      benchmark::Counter(double(holes), benchmark::Counter::kIsIterationInvariantRate);
}
BENCHMARK(BM_fill_holes)->ArgName("holes%")->Arg(1)->Arg(5)->Arg(20)->Unit(benchmark::kMillisecond);

}  // namespace

BENCHMARK_MAIN();
