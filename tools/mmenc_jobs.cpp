#include "mmenc_jobs.h"

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cstdio>
#include <exception>
#include <mutex>
#include <nlohmann/json.hpp>
#include <span>
#include <string>
#include <thread>

#include "io/image_io.h"
#include "mm/bitstream/concatenate.h"
#include "mmenc_options.h"

namespace mm::cli {

int segment_spacing(const mm::enc::SequenceSettings& settings) {
  return std::max(1, settings.adaptive_keyframes ? settings.max_keyint : settings.keyint);
}

std::vector<std::pair<std::uint32_t, std::uint32_t>> plan_segments(std::size_t frames, int wanted, int align,
                                                                   int min_frames) {
  std::vector<std::pair<std::uint32_t, std::uint32_t>> ranges;
  if (frames == 0) return ranges;
  const std::size_t step = std::size_t(std::max(1, align));
  // Segments are made of whole steps ("units"); the last one also takes the
  // frames after the last whole unit.
  const std::size_t units = frames / step;
  const std::size_t min_units =
      std::max<std::size_t>(1, (std::size_t(std::max(1, min_frames)) + step - 1) / step);
  std::size_t n = std::size_t(std::max(1, wanted));
  n = std::min(n, std::max<std::size_t>(1, units / min_units));
  for (std::size_t i = 0; i < n; ++i) {
    const std::size_t first = i * units / n * step;
    const std::size_t next = i + 1 == n ? frames : (i + 1) * units / n * step;
    ranges.emplace_back(std::uint32_t(first), std::uint32_t(next - 1));
  }
  return ranges;
}

namespace {

struct Segment {
  std::uint32_t first = 0, last = 0;
  std::vector<std::uint8_t> stream;
  mm::enc::SequenceStats stats;
  double seconds = 0;
  std::exception_ptr error;
};

// Runs encode_one on every segment, `jobs` at a time, each thread taking the
// next segment not yet taken.
void run_segments(std::vector<Segment>& segments, int jobs, const SegmentEncoder& encode_one) {
  std::atomic<std::size_t> next{0};
  auto worker = [&] {
    for (std::size_t i; (i = next.fetch_add(1)) < segments.size();) {
      Segment& s = segments[i];
      const auto start = std::chrono::steady_clock::now();
      try {
        s.stream = encode_one(s.first, std::size_t(s.last - s.first) + 1, s.stats);
      } catch (...) {
        s.error = std::current_exception();
      }
      s.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    }
  };
  const std::size_t threads = std::min<std::size_t>(std::size_t(std::max(1, jobs)), segments.size());
  std::vector<std::thread> pool;
  for (std::size_t t = 1; t < threads; ++t) pool.emplace_back(worker);
  worker();
  for (std::thread& t : pool) t.join();
}

nlohmann::json jobs_json(const std::vector<Segment>& segments, std::size_t bytes, int jobs, double wall) {
  nlohmann::json list = nlohmann::json::array();
  std::size_t frames = 0, keyframes = 0;
  double encode_seconds = 0;
  for (const Segment& s : segments) {
    list.push_back({{"first", s.first},
                    {"last", s.last},
                    {"frames", s.stats.frames},
                    {"keyframes", s.stats.keyframes},
                    {"bytes", s.stream.size()},
                    {"seconds", s.seconds}});
    frames += s.stats.frames;
    keyframes += s.stats.keyframes;
    encode_seconds += s.seconds;
  }
  return {{"jobs", jobs},           {"segments", list}, {"frames", frames},
          {"keyframes", keyframes}, {"bytes", bytes},   {"segment_seconds", encode_seconds},
          {"wall_seconds", wall}};
}

}  // namespace

int encode_segments(const MmencOptions& o, std::size_t frames, const SegmentEncoder& encode_one) {
  const int spacing = segment_spacing(o.settings);
  const int min_frames = o.segment_min > 0 ? o.segment_min : 3 * spacing;
  const int wanted = o.segments > 0 ? o.segments : std::max(1, o.jobs);
  const auto ranges = plan_segments(frames, wanted, o.settings.adaptive_keyframes ? 1 : spacing, min_frames);
  if (o.print_segments) {
    for (const auto& [a, b] : ranges) std::printf("%u:%u\n", a, b);
    return 0;
  }
  std::vector<Segment> segments(ranges.size());
  for (std::size_t i = 0; i < ranges.size(); ++i) {
    segments[i].first = ranges[i].first;
    segments[i].last = ranges[i].second;
  }
  const int jobs = std::max(1, o.jobs);
  const auto start = std::chrono::steady_clock::now();
  run_segments(segments, jobs, encode_one);
  int status = 0;
  for (const Segment& s : segments) {
    if (!s.error) continue;
    try {
      std::rethrow_exception(s.error);
    } catch (const std::exception& e) {
      std::fprintf(stderr, "mmenc: %s: segment %u:%u: %s\n", o.input.c_str(), s.first, s.last, e.what());
    } catch (...) {
      std::fprintf(stderr, "mmenc: %s: segment %u:%u failed\n", o.input.c_str(), s.first, s.last);
    }
    status = 1;
  }
  if (status != 0) return status;
  std::vector<std::span<const std::uint8_t>> spans;
  for (const Segment& s : segments) spans.emplace_back(s.stream);
  std::vector<std::uint8_t> joined;
  std::string error;
  std::size_t failed = mm::bs::kNoSegment;
  if (!mm::bs::concatenate_streams(spans, joined, error, failed)) {
    if (failed == mm::bs::kNoSegment)
      std::fprintf(stderr, "mmenc: joining the segments: %s\n", error.c_str());
    else
      std::fprintf(stderr, "mmenc: joining segment %u:%u: %s\n", segments[failed].first,
                   segments[failed].last, error.c_str());
    return 1;
  }
  const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  mm::io::write_binary_file(o.output, joined);
  if (!o.stats_path.empty())
    mm::io::write_text_file(o.stats_path, jobs_json(segments, joined.size(), jobs, wall).dump(2) + "\n");
  if (!o.quiet) {
    std::size_t keyframes = 0;
    double busy = 0;
    for (const Segment& s : segments) {
      keyframes += s.stats.keyframes;
      busy += s.seconds;
      std::fprintf(stderr, "mmenc: segment %u:%u: %zu keyframes, %zu bytes, %.2f s\n", s.first, s.last,
                   s.stats.keyframes, s.stream.size(), s.seconds);
    }
    std::fprintf(stderr,
                 "mmenc: %zu frames in %zu segments (--jobs %d) -> %s: %zu bytes, %zu keyframes, %.2f s "
                 "(segments %.2f s)\n",
                 frames, segments.size(), jobs, o.output.c_str(), joined.size(), keyframes, wall, busy);
  }
  return 0;
}

}  // namespace mm::cli
