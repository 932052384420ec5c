// mmenc: rendered frames + depth + cameras (transforms.json) in, one
// morph-map stream out.
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <exception>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>

#include "common/cli_util.h"
#include "common/frame_list.h"
#include "input/sequence_reader.h"
#include "io/image_io.h"
#include "mm/encoder/lattice_encoder.h"
#include "mm/encoder/sequence_encoder.h"
#include "mmenc_jobs.h"
#include "mmenc_options.h"

namespace {

using mm::cli::MmencOptions;

nlohmann::json stats_json(const mm::enc::SequenceStats& s, const mm::input::SequenceInfo& seq) {
  const double pixels = double(seq.width) * seq.height;
  return {{"frames", s.frames},
          {"keyframes", s.keyframes},
          {"keyframe_indices", s.keyframe_indices},
          {"predicted_keyframes", s.predicted_keyframes},
          {"keyframe_payloads_if_intra", s.bytes_intra_equivalent},
          {"faces", s.faces},
          {"arcs_tried", s.arcs_tried},
          {"width", seq.width},
          {"height", seq.height},
          {"bytes",
           {{"total", s.bytes_total},
            {"keyframes", s.bytes_keyframes},
            {"intra_keyframes", s.bytes_keyframes - s.bytes_predicted_keyframes},
            {"predicted_keyframes", s.bytes_predicted_keyframes},
            {"maps", s.bytes_maps},
            {"hole_pixels", s.bytes_holes},
            {"residuals", s.bytes_residuals},
            {"other", s.bytes_other}}},
          {"bytes_per_frame", s.frames ? double(s.bytes_total) / double(s.frames) : 0.0},
          {"bits_per_pixel", s.frames ? 8.0 * double(s.bytes_total) / (double(s.frames) * pixels) : 0.0},
          {"blocks", s.blocks},
          {"block_pixels", s.block_pixels},
          {"pixels_per_block", s.blocks ? double(s.block_pixels) / double(s.blocks) : 0.0},
          {"map_bytes_per_block", s.blocks ? double(s.bytes_maps) / double(s.blocks) : 0.0},
          {"quadratic_blocks", s.quadratic_blocks},
          {"projective_faces", s.projective_faces},
          {"priority_violations", s.priority_violations},
          {"keyframe_quality", s.keyframe_quality},
          {"patched_frames", s.patched_frames},
          {"residual_frames", s.residual_frames},
          {"patch_tiles", s.patch_tiles},
          {"patch_candidates", s.patch_candidates},
          {"rd_lambda", s.rd_lambda},
          {"residual_rd_lambda", s.residual_rd_lambda},
          {"encoder_psnr", std::isfinite(s.encoder_psnr) ? nlohmann::json(s.encoder_psnr) : nlohmann::json()},
          {"target_met", s.target_met},
          {"rendered_frames", s.rendered_frames},
          {"sent_pixels",
           {{"frames", s.sent_pixel_frames}, {"pixels", s.sent_pixels}, {"bytes", s.bytes_sent_pixels}}},
          {"missing_pixels", s.missing_pixels},
          {"encode_seconds", s.seconds}};
}

double kbps(std::size_t bytes, std::size_t frames, const mm::enc::SequenceSettings& s) {
  return frames ? 8.0 * double(bytes) / 1000.0 / (double(frames) * s.fps_den / s.fps_num) : 0.0;
}

// --frames: the segment [first, first + count) of the input, the whole input
// by default. False, with the message printed, for a bad range.
bool segment_of(const MmencOptions& o, const mm::input::SequenceInfo& seq, std::size_t& first,
                std::size_t& count) {
  first = 0;
  count = seq.frames.size();
  if (o.frames_text.empty()) return true;
  const auto range = mm::cli::parse_range(o.frames_text, std::uint32_t(seq.frames.size()));
  if (!range) {
    std::fprintf(stderr, "mmenc: --frames '%s' is not a range inside 0:%zu of %s\n", o.frames_text.c_str(),
                 seq.frames.size() - 1, o.input.c_str());
    return false;
  }
  first = range->first;
  count = std::size_t(range->second - range->first) + 1;
  return true;
}

// The input frames [first, first + count) as the encoder reads them: a
// segment is a stream of its own whose frame 0 is input frame `first`.
mm::enc::FrameSource source_of(const mm::input::SequenceInfo& seq, std::size_t first, std::size_t count,
                               bool alpha) {
  mm::enc::FrameSource source;
  source.frame_count = count;
  source.width = seq.width;
  source.height = seq.height;
  source.camera = [&seq, first](std::size_t i) { return seq.frames[first + i].camera; };
  source.load = [&seq, first, alpha](std::size_t i, mm::RgbImage& color, mm::DepthImage& depth) {
    mm::input::FrameData f = mm::input::load_frame(seq, first + i, alpha);
    color = std::move(f.color);
    depth = std::move(f.depth);
  };
  source.lattice = [&seq, first](std::size_t i) {
    return std::pair{seq.frames[first + i].lattice_col, seq.frames[first + i].lattice_row};
  };
  if (std::any_of(seq.frames.begin(), seq.frames.end(), [](const auto& f) { return !f.rendered(); })) {
    source.rendered = [&seq, first](std::size_t i) { return seq.frames[first + i].rendered(); };
    // A cheap depth pass: the encoder finds the surfaces no keyframe sees.
    source.depth_only = [&seq, first](std::size_t i, mm::DepthImage& depth) {
      if (seq.frames[first + i].depth_path.empty()) return false;
      depth = mm::input::load_depth(seq, first + i);
      return true;
    };
  }
  return source;
}

std::string frame_file(std::size_t frame) {
  char name[32];
  std::snprintf(name, sizeof name, "frame_%05zu.png", frame);
  return name;
}

// --sent-pixels DIR: DIR/frame_NNNNN.png, RGBA with alpha 255 where the
// pixel was rendered (mmscene --pixels writes them so).
void add_sent_pixels(mm::enc::FrameSource& source, const std::filesystem::path& dir, std::size_t first) {
  source.sent_pixels = [dir, first, w = source.width, h = source.height](std::size_t i, mm::RgbImage& color,
                                                                         std::vector<std::uint8_t>& mask) {
    const std::filesystem::path file = dir / frame_file(first + i);
    if (!std::filesystem::exists(file)) return false;
    if (!mm::io::read_rgba8(file, color, mask))
      throw std::runtime_error(file.string() + ": sent pixels need an alpha channel (255 = rendered)");
    if (color.width != w || color.height != h)
      throw std::runtime_error(file.string() + ": is " + std::to_string(color.width) + "x" +
                               std::to_string(color.height) + ", the frames are " + std::to_string(w) + "x" +
                               std::to_string(h));
    for (std::uint8_t& m : mask) m = m == 255;
    return true;
  };
}

// --keyframes: the list in input frame numbers, made relative to the
// segment [first, first + count). False, with the message printed, if it is
// not a list of frames of the segment.
bool keyframes_of(const MmencOptions& o, const mm::input::SequenceInfo& seq, std::size_t first,
                  std::size_t count, std::vector<std::size_t>& keys) {
  keys.clear();
  if (o.keyframes_text.empty()) return true;
  std::string error;
  const auto list = mm::cli::parse_frame_list(o.keyframes_text, int(seq.frames.size()), error);
  if (!list) {
    std::fprintf(stderr, "mmenc: --keyframes '%s': %s\n", o.keyframes_text.c_str(), error.c_str());
    return false;
  }
  for (int f : *list)
    if (std::size_t(f) >= first && std::size_t(f) < first + count) keys.push_back(std::size_t(f) - first);
  if (keys.empty() || keys.front() != 0 || keys.back() != count - 1) {
    std::fprintf(stderr, "mmenc: --keyframes '%s' must hold the first and last frames, %zu and %zu\n",
                 o.keyframes_text.c_str(), first, first + count - 1);
    return false;
  }
  return true;
}

// --write-masks DIR: the missing pixels of each frame that was not rendered,
// and their counts in DIR/masks.json.
class MaskWriter {
 public:
  MaskWriter(std::filesystem::path dir, std::size_t first, int width, int height)
      : dir_(std::move(dir)), first_(first), width_(width), height_(height) {
    std::filesystem::create_directories(dir_);
  }
  void write(std::size_t i, const mm::enc::MissingPixels& m) {
    mm::RgbImage image(width_, height_);
    for (std::size_t p = 0; p < m.reasons.size(); ++p)
      if (m.reasons[p]) std::fill_n(&image.pixels[3 * p], 3, std::uint8_t{255});
    mm::io::write_png(dir_ / frame_file(first_ + i), image);
    frames_.push_back({{"frame", first_ + i},
                       {"holes", m.holes},
                       {"disagree", m.disagree},
                       {"unseen", m.unseen},
                       {"total", m.total}});
    total_ += m.total;
  }
  void finish(double disagreement_levels) const {
    const nlohmann::json summary = {{"width", width_},
                                    {"height", height_},
                                    {"disagreement_levels", disagreement_levels},
                                    {"frames", frames_},
                                    {"missing_pixels", total_}};
    mm::io::write_text_file(dir_ / "masks.json", summary.dump(1) + "\n");
  }

 private:
  std::filesystem::path dir_;
  std::size_t first_;
  int width_, height_;
  nlohmann::json frames_ = nlohmann::json::array();
  std::size_t total_ = 0;
};

// A lattice of viewpoints: triangles of nodes.
int encode_lattice(const MmencOptions& o, const mm::enc::FrameSource& source, mm::cli::Progress& bar) {
  const mm::enc::SequenceSettings& settings = o.settings;
  mm::enc::LatticeSettings ls;
  ls.step = o.lattice_step;
  ls.arc.threshold_px = settings.arc.threshold_px;
  ls.arc.max_block_log2 = settings.arc.max_block_log2;
  ls.keyframe = settings.keyframe;
  ls.fps_num = settings.fps_num;
  ls.fps_den = settings.fps_den;
  mm::enc::LatticeStats lstats;
  const std::vector<std::uint8_t> stream = mm::enc::encode_lattice(
      source, ls, lstats, [&](std::size_t done, std::size_t total) { bar.update(int(done), int(total)); });
  mm::io::write_binary_file(o.output, stream);
  if (!o.quiet)
    std::fprintf(stderr,
                 "mmenc: %dx%d lattice -> %s: %zu bytes (%zu nodes every %d positions: keyframes %zu; %zu "
                 "triangles: maps %zu), %zu blocks, %.2f s\n",
                 lstats.cols, lstats.rows, o.output.c_str(), lstats.bytes_total, lstats.nodes, o.lattice_step,
                 lstats.bytes_keyframes, lstats.faces, lstats.bytes_maps, lstats.blocks, lstats.seconds);
  return 0;
}

// The summary of a sequence's encoding and, with --bitrate, whether it fit.
void report_sequence(const MmencOptions& o, const mm::enc::SequenceStats& stats) {
  const mm::enc::SequenceSettings& settings = o.settings;
  if (!o.quiet)
    std::fprintf(stderr,
                 "mmenc: %zu frames (%zu keyframes, %zu predicted) -> %s: %zu bytes (keyframes %zu, of them "
                 "predicted %zu; "
                 "maps %zu, residuals %zu in %zu frames, sent pixels %zu in "
                 "%zu "
                 "tiles of %zu frames, other %zu), "
                 "%.0f bytes/frame, %.1f kbit/s, %zu blocks (%.1f px/block, %.2f map bytes/block), %.2f s\n",
                 stats.frames, stats.keyframes, stats.predicted_keyframes, o.output.c_str(),
                 stats.bytes_total, stats.bytes_keyframes, stats.bytes_predicted_keyframes, stats.bytes_maps,
                 stats.bytes_residuals, stats.residual_frames, stats.bytes_holes, stats.patch_tiles,
                 stats.patched_frames, stats.bytes_other, double(stats.bytes_total) / double(stats.frames),
                 kbps(stats.bytes_total, stats.frames, settings), stats.blocks,
                 stats.blocks ? double(stats.block_pixels) / double(stats.blocks) : 0.0,
                 stats.blocks ? double(stats.bytes_maps) / double(stats.blocks) : 0.0, stats.seconds);
  if (stats.rendered_frames < stats.frames && !o.quiet)
    std::fprintf(stderr,
                 "mmenc: %zu of %zu frames were rendered; sent pixels: %zu in %zu frames (%zu bytes); "
                 "missing pixels written: %zu\n",
                 stats.rendered_frames, stats.frames, stats.sent_pixels, stats.sent_pixel_frames,
                 stats.bytes_sent_pixels, stats.missing_pixels);
  if (settings.target_psnr > 0 && !o.quiet)
    std::fprintf(stderr, "mmenc: --psnr-target %.2f dB: %s %.2f dB with quality %d\n", settings.target_psnr,
                 stats.target_met ? "reached" : "NOT reached, best", stats.encoder_psnr,
                 stats.keyframe_quality);
  if (settings.target_bytes == 0) return;
  if (stats.target_met) {
    if (!o.quiet)
      std::fprintf(stderr, "mmenc: --bitrate %.1f: reached %.1f kbit/s with keyframe quality %d\n",
                   o.bitrate_kbps, kbps(stats.bytes_total, stats.frames, settings), stats.keyframe_quality);
  } else {
    std::fprintf(stderr,
                 "mmenc: warning: --bitrate %.1f is out of reach with these keyframes: %.1f kbit/s at "
                 "keyframe quality 0 (a lower --psnr-target places fewer keyframes)\n",
                 o.bitrate_kbps, kbps(stats.bytes_total, stats.frames, settings));
  }
}

// One sequence of keyframes and faces (and --stats).
int encode_sequence(const MmencOptions& o, const mm::input::SequenceInfo& seq,
                    const mm::enc::FrameSource& source, std::size_t first, mm::cli::Progress& bar) {
  mm::enc::SequenceStats stats;
  mm::enc::SequenceSettings settings = o.settings;
  std::optional<MaskWriter> masks;
  if (!o.masks_dir.empty()) {
    masks.emplace(o.masks_dir, first, seq.width, seq.height);
    settings.on_missing_pixels = [&](std::size_t f, const mm::enc::MissingPixels& m) { masks->write(f, m); };
  }
  const std::vector<std::uint8_t> stream = mm::enc::encode_sequence(
      source, settings, stats,
      [&](std::size_t done, std::size_t total) { bar.update(int(done), int(total)); });
  mm::io::write_binary_file(o.output, stream);
  if (masks) masks->finish(settings.disagreement_levels);
  if (!o.stats_path.empty()) mm::io::write_text_file(o.stats_path, stats_json(stats, seq).dump(2) + "\n");
  report_sequence(o, stats);
  return 0;
}

// --bitrate's size target for `count` frames, bytes.
std::size_t target_bytes_of(const MmencOptions& o, std::size_t count) {
  const double seconds = double(count) * o.settings.fps_den / o.settings.fps_num;
  return std::size_t(std::max(1.0, o.bitrate_kbps * 1000.0 / 8.0 * seconds));
}

// Reads the input and encodes it (or the --frames segment). The exit status;
// throws on unreadable input or an unwritable output.
int encode(MmencOptions& o) {
  const mm::input::SequenceInfo seq = mm::input::read_sequence(o.input);
  if (seq.width > 16384 || seq.height > 16384) {
    std::fprintf(stderr, "mmenc: %s: frames of %dx%d exceed the format's 16384 limit\n", o.input.c_str(),
                 seq.width, seq.height);
    return 1;
  }
  std::size_t first = 0, count = 0;
  if (!segment_of(o, seq, first, count)) return 2;
  mm::enc::FrameSource source = source_of(seq, first, count, o.settings.alpha);
  if (!keyframes_of(o, seq, first, count, o.settings.keyframes)) return 2;
  if (!o.sent_pixels_dir.empty()) {
    if (!std::filesystem::is_directory(o.sent_pixels_dir)) {
      std::fprintf(stderr, "mmenc: --sent-pixels '%s' is not a directory\n", o.sent_pixels_dir.c_str());
      return 2;
    }
    add_sent_pixels(source, o.sent_pixels_dir, first);
  }
  if (o.bitrate_kbps > 0) {
    if (o.settings.keyframe.lossless) {
      std::fprintf(stderr, "mmenc: --bitrate needs lossy keyframes; drop --lossless\n");
      return 2;
    }
    o.settings.target_bytes = target_bytes_of(o, count);
  }
  // --jobs: closed segments in parallel, each as --frames would encode it, joined as mmcat does.
  if (o.jobs > 0 || o.print_segments)
    return mm::cli::encode_segments(
        o, seq.frames.size(), [&](std::size_t f, std::size_t n, mm::enc::SequenceStats& segment_stats) {
          mm::enc::SequenceSettings s = o.settings;
          if (o.bitrate_kbps > 0) s.target_bytes = target_bytes_of(o, n);
          return mm::enc::encode_sequence(source_of(seq, f, n, s.alpha), s, segment_stats);
        });
  mm::cli::Progress bar("mmenc", !o.quiet && isatty(STDERR_FILENO) != 0);
  // A lattice of viewpoints (every frame with a lattice_index) becomes
  // triangles of nodes unless asked otherwise.
  const bool lattice = !o.no_lattice && o.frames_text.empty() &&
                       std::all_of(seq.frames.begin(), seq.frames.end(),
                                   [](const auto& f) { return f.lattice_col >= 0 && f.lattice_row >= 0; });
  if (lattice && o.settings.alpha) {
    std::fprintf(stderr, "mmenc: --alpha is not supported for lattices yet (use --no-lattice)\n");
    return 2;
  }
  if (lattice && source.rendered) {
    std::fprintf(stderr, "mmenc: %s: a lattice needs every frame rendered (use --no-lattice)\n",
                 o.input.c_str());
    return 2;
  }
  return lattice ? encode_lattice(o, source, bar) : encode_sequence(o, seq, source, first, bar);
}

}  // namespace

int main(int argc, char** argv) {
  MmencOptions options;
  if (const auto exit_status = mm::cli::parse_mmenc_options(argc, argv, options)) return *exit_status;
  try {
    return encode(options);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "mmenc: %s\n", e.what());
    return 1;
  }
}
