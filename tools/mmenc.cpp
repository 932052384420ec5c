// mmenc: rendered frames + depth + cameras (transforms.json) in, one
// morph-map stream out.
#include <unistd.h>

#include <CLI/CLI.hpp>
#include <algorithm>
#include <cstdio>
#include <exception>
#include <nlohmann/json.hpp>
#include <string>

#include "common/cli_util.h"
#include "input/sequence_reader.h"
#include "io/image_io.h"
#include "mm/encoder/lattice_encoder.h"
#include "mm/encoder/sequence_encoder.h"

namespace {

nlohmann::json stats_json(const mm::enc::SequenceStats& s, const mm::input::SequenceInfo& seq) {
  const double pixels = double(seq.width) * seq.height;
  return {{"frames", s.frames},
          {"keyframes", s.keyframes},
          {"keyframe_indices", s.keyframe_indices},
          {"faces", s.faces},
          {"arcs_tried", s.arcs_tried},
          {"width", seq.width},
          {"height", seq.height},
          {"bytes",
           {{"total", s.bytes_total},
            {"keyframes", s.bytes_keyframes},
            {"maps", s.bytes_maps},
            {"hole_pixels", s.bytes_holes},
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
          {"patch_tiles", s.patch_tiles},
          {"patch_candidates", s.patch_candidates},
          {"rd_lambda", s.rd_lambda},
          {"target_met", s.target_met},
          {"encode_seconds", s.seconds}};
}

double kbps(std::size_t bytes, std::size_t frames, const mm::enc::SequenceSettings& s) {
  return frames ? 8.0 * double(bytes) / 1000.0 / (double(frames) * s.fps_den / s.fps_num) : 0.0;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{
      "mmenc: encode a rendered camera move (transforms.json + colour + depth) into a morph-map stream",
      "mmenc"};
  std::string input, output, stats_path, fps_text = "30";
  int quality = 80, speed = 6, max_block = 32, max_keyint = 64;
  std::string keyint_text = "auto";
  double psnr_target = 35.0, psnr_drop = 4.0;
  double threshold = 1.0, quadratic_tolerance = 0.25;
  bool lossless = false, nearest = false, no_quadratic = false, quiet = false;
  app.add_option("input", input, "transforms.json of the sequence")->required();
  app.add_option("-o,--output", output, "Output stream (.mmv)")->required();
  app.add_option("--keyint", keyint_text,
                 "Frames from one keyframe to the next; auto: a keyframe only where the in-betweens "
                 "would fall below --psnr-target; rd: where a keyframe costs less per frame than a longer "
                 "arc (bits plus error at the keyframe codec's exchange rate)")
      ->capture_default_str();
  app.add_option(
         "--psnr-target", psnr_target,
         "With --keyint auto: the worst in-between's PSNR to keep, dB, where interpolation can reach it")
      ->capture_default_str()
      ->check(CLI::Range(0.0, 100.0));
  app.add_option("--psnr-drop", psnr_drop,
                 "With --keyint auto: where --psnr-target is out of reach, how far below the shortest arc's "
                 "quality an arc may fall, dB")
      ->capture_default_str()
      ->check(CLI::Range(0.0, 100.0));
  app.add_option("--max-keyint", max_keyint, "With --keyint auto: the longest arc, frames")
      ->capture_default_str()
      ->check(CLI::Range(1, 1 << 20));
  app.add_option("--threshold", threshold, "Quadtree threshold: largest offset spread in a block, px")
      ->capture_default_str()
      ->check(CLI::Range(0.0, 1000.0));
  app.add_option("--max-block", max_block, "Largest block side (power of two, 1..256)")
      ->capture_default_str();
  app.add_flag("--lossless", lossless, "Lossless keyframes (MED prediction + zstd)");
  app.add_option("--quality", quality, "Lossy keyframe quality, 0..100 (AV1 intra)")
      ->capture_default_str()
      ->check(CLI::Range(0, 100));
  double bitrate_kbps = 0;
  app.add_option("--bitrate", bitrate_kbps,
                 "Size target, kbit/s at the frame rate: keyframes placed as for --psnr-target, then the "
                 "highest --quality whose stream fits")
      ->check(CLI::PositiveNumber);
  app.add_option("--speed", speed, "AV1 encoder speed (libaom cpu-used), 0..9")
      ->capture_default_str()
      ->check(CLI::Range(0, 9));
  app.add_option("--quadratic-tolerance", quadratic_tolerance,
                 "Add a quadratic term where the linear trajectory misses by more than this, px")
      ->capture_default_str();
  app.add_flag("--no-quadratic", no_quadratic, "Linear trajectories only (the paper's model)");
  std::string motion = "auto";
  app.add_option(
         "--motion", motion,
         "Block motion: trajectory (linear/quadratic in t, the paper), projective (exact reprojection "
         "of each block, rotation removed), or auto (whichever is closer per arc)")
      ->capture_default_str()
      ->check(CLI::IsMember({"auto", "trajectory", "projective"}));
  bool patches = false, patch_any_tile = false;
  double patch_lambda = 1.0;
  app.add_flag("--patches,!--no-patches", patches,
               "Send pixels of in-betweens where the hole fill misses by more than they cost (off by "
               "default: on the museum paths they cost more rate than they give PSNR, see the README)");
  app.add_option(
         "--patch-lambda", patch_lambda,
         "Price of sent pixels relative to the keyframe codec's rate-distortion slope (higher: fewer)")
      ->capture_default_str()
      ->check(CLI::Range(0.0, 1e6));
  app.add_flag("--patch-any-tile", patch_any_tile,
               "Let sent tiles correct any region interpolation gets wrong, not only holes");
  std::string quadtree = "threshold";
  double map_lambda = 1.0;
  app.add_option("--quadtree", quadtree,
                 "Block splitting: threshold (split while a block's offsets spread more than --threshold) "
                 "or rd (split where the error saved is worth the bits, at the keyframe codec's rate)")
      ->capture_default_str()
      ->check(CLI::IsMember({"threshold", "rd"}));
  app.add_option("--map-lambda", map_lambda, "With --quadtree rd: price of block bits (higher: fewer blocks)")
      ->capture_default_str()
      ->check(CLI::Range(0.0, 1e6));
  app.add_flag("--nearest", nearest, "Nearest-pixel block copies instead of 1/16 px bilinear");
  app.add_option("--fps", fps_text, "Frame rate, N or N/D")->capture_default_str();
  app.add_option("--stats", stats_path, "Write statistics (sizes by part, blocks) as JSON");
  std::string frames_text;
  bool no_lattice = false;
  int lattice_step = 2;
  app.add_option("--lattice-step", lattice_step,
                 "For a lattice of viewpoints (every frame has lattice_index): nodes every N positions, "
                 "each cell of nodes two triangles")
      ->capture_default_str()
      ->check(CLI::Range(1, 1 << 16));
  app.add_flag("--no-lattice", no_lattice, "Encode a lattice's frames as one sequence instead");
  app.add_option("--frames", frames_text,
                 "Encode only frames A:B (inclusive) as a closed segment; join segments with mmcat");
  bool alpha = false;
  app.add_flag("--alpha", alpha,
               "A sprite (paper 4.4): the images' alpha channel says which pixels are the object (alpha 0: "
               "not); the stream has alpha, carries only the object's pixels and fills no holes");
  app.add_flag("-q,--quiet", quiet, "No progress bar or summary");
  CLI11_PARSE(app, argc, argv);

  if (max_block < 1 || max_block > 256 || (max_block & (max_block - 1))) {
    std::fprintf(stderr, "mmenc: --max-block %d is not a power of two in 1..256\n", max_block);
    return 2;
  }
  mm::enc::SequenceSettings settings;
  unsigned num = 0, den = 1;
  if (std::sscanf(fps_text.c_str(), "%u/%u", &num, &den) < 1 || num == 0 || den == 0) {
    std::fprintf(stderr, "mmenc: --fps '%s' is not N or N/D\n", fps_text.c_str());
    return 2;
  }
  settings.fps_num = num;
  settings.fps_den = den;
  if (keyint_text == "auto" || keyint_text == "rd") {
    settings.adaptive_keyframes = true;
    settings.rd_keyframes = keyint_text == "rd";
  } else {
    try {
      std::size_t used = 0;
      settings.keyint = std::stoi(keyint_text, &used);
      if (used != keyint_text.size() || settings.keyint < 1) throw std::invalid_argument("keyint");
    } catch (const std::exception&) {
      std::fprintf(stderr, "mmenc: --keyint '%s' is not a positive number, auto or rd\n",
                   keyint_text.c_str());
      return 2;
    }
  }
  settings.psnr_target = psnr_target;
  settings.psnr_drop = psnr_drop;
  settings.max_keyint = max_keyint;
  settings.arc.threshold_px = threshold;
  settings.arc.allow_quadratic = !no_quadratic;
  settings.arc.quadratic_tolerance_px = quadratic_tolerance;
  settings.arc.motion_model = motion == "auto" ? -1 : motion == "projective" ? 1 : 0;
  settings.arc.max_block_log2 = 0;
  while ((1 << settings.arc.max_block_log2) < max_block) ++settings.arc.max_block_log2;
  settings.keyframe.lossless = lossless;
  settings.keyframe.quality = quality;
  settings.keyframe.speed = speed;
  settings.bilinear = !nearest;
  settings.hole_patches = patches;
  settings.rd_quadtree = quadtree == "rd";
  settings.map_lambda = map_lambda;
  settings.patch_lambda = patch_lambda;
  settings.patch_any_tile = patch_any_tile;
  settings.alpha = alpha;
  if (alpha && patches) {
    std::fprintf(stderr,
                 "mmenc: --alpha and --patches do not go together (a sprite's holes are transparent)\n");
    return 2;
  }

  try {
    const mm::input::SequenceInfo seq = mm::input::read_sequence(input);
    if (seq.width > 16384 || seq.height > 16384) {
      std::fprintf(stderr, "mmenc: %s: frames of %dx%d exceed the format's 16384 limit\n", input.c_str(),
                   seq.width, seq.height);
      return 1;
    }
    // A segment is a stream of its own whose frame 0 is input frame `first`.
    std::size_t first = 0, count = seq.frames.size();
    if (!frames_text.empty()) {
      const auto range = mm::cli::parse_range(frames_text, std::uint32_t(seq.frames.size()));
      if (!range) {
        std::fprintf(stderr, "mmenc: --frames '%s' is not a range inside 0:%zu of %s\n", frames_text.c_str(),
                     seq.frames.size() - 1, input.c_str());
        return 2;
      }
      first = range->first;
      count = std::size_t(range->second - range->first) + 1;
    }
    mm::enc::FrameSource source;
    source.frame_count = count;
    source.width = seq.width;
    source.height = seq.height;
    source.camera = [&](std::size_t i) { return seq.frames[first + i].camera; };
    source.load = [&](std::size_t i, mm::RgbImage& color, mm::DepthImage& depth) {
      mm::input::FrameData f = mm::input::load_frame(seq, first + i, alpha);
      color = std::move(f.color);
      depth = std::move(f.depth);
    };
    source.lattice = [&](std::size_t i) {
      return std::pair{seq.frames[first + i].lattice_col, seq.frames[first + i].lattice_row};
    };
    if (bitrate_kbps > 0) {
      if (lossless) {
        std::fprintf(stderr, "mmenc: --bitrate needs lossy keyframes; drop --lossless\n");
        return 2;
      }
      const double seconds = double(count) * settings.fps_den / settings.fps_num;
      settings.target_bytes = std::size_t(std::max(1.0, bitrate_kbps * 1000.0 / 8.0 * seconds));
    }
    mm::cli::Progress bar("mmenc", !quiet && isatty(STDERR_FILENO) != 0);
    // A lattice of viewpoints (every frame with a lattice_index) becomes
    // triangles of nodes unless asked otherwise.
    const bool lattice = !no_lattice && frames_text.empty() &&
                         std::all_of(seq.frames.begin(), seq.frames.end(),
                                     [](const auto& f) { return f.lattice_col >= 0 && f.lattice_row >= 0; });
    if (lattice && alpha) {
      std::fprintf(stderr, "mmenc: --alpha is not supported for lattices yet (use --no-lattice)\n");
      return 2;
    }
    if (lattice) {
      mm::enc::LatticeSettings ls;
      ls.step = lattice_step;
      ls.arc.threshold_px = settings.arc.threshold_px;
      ls.arc.max_block_log2 = settings.arc.max_block_log2;
      ls.keyframe = settings.keyframe;
      ls.fps_num = settings.fps_num;
      ls.fps_den = settings.fps_den;
      mm::enc::LatticeStats lstats;
      const std::vector<std::uint8_t> stream = mm::enc::encode_lattice(
          source, ls, lstats,
          [&](std::size_t done, std::size_t total) { bar.update(int(done), int(total)); });
      mm::io::write_binary_file(output, stream);
      if (!quiet)
        std::printf(
            "mmenc: %dx%d lattice -> %s: %zu bytes (%zu nodes every %d positions: keyframes %zu; %zu "
            "triangles: maps %zu), %zu blocks, %.2f s\n",
            lstats.cols, lstats.rows, output.c_str(), lstats.bytes_total, lstats.nodes, lattice_step,
            lstats.bytes_keyframes, lstats.faces, lstats.bytes_maps, lstats.blocks, lstats.seconds);
      return 0;
    }
    mm::enc::SequenceStats stats;
    const std::vector<std::uint8_t> stream = mm::enc::encode_sequence(
        source, settings, stats,
        [&](std::size_t done, std::size_t total) { bar.update(int(done), int(total)); });
    mm::io::write_binary_file(output, stream);
    if (!stats_path.empty()) mm::io::write_text_file(stats_path, stats_json(stats, seq).dump(2) + "\n");
    if (!quiet)
      std::printf(
          "mmenc: %zu frames (%zu keyframes) -> %s: %zu bytes (keyframes %zu, maps %zu, sent pixels %zu in "
          "%zu "
          "tiles of %zu frames, other %zu), "
          "%.0f bytes/frame, %.1f kbit/s, %zu blocks (%.1f px/block, %.2f map bytes/block), %.2f s\n",
          stats.frames, stats.keyframes, output.c_str(), stats.bytes_total, stats.bytes_keyframes,
          stats.bytes_maps, stats.bytes_holes, stats.patch_tiles, stats.patched_frames, stats.bytes_other,
          double(stats.bytes_total) / double(stats.frames), kbps(stats.bytes_total, stats.frames, settings),
          stats.blocks, stats.blocks ? double(stats.block_pixels) / double(stats.blocks) : 0.0,
          stats.blocks ? double(stats.bytes_maps) / double(stats.blocks) : 0.0, stats.seconds);
    if (settings.target_bytes > 0) {
      if (stats.target_met) {
        if (!quiet)
          std::printf("mmenc: --bitrate %.1f: reached %.1f kbit/s with keyframe quality %d\n", bitrate_kbps,
                      kbps(stats.bytes_total, stats.frames, settings), stats.keyframe_quality);
      } else {
        std::fprintf(stderr,
                     "mmenc: warning: --bitrate %.1f is out of reach with these keyframes: %.1f kbit/s at "
                     "keyframe quality 0 (a lower --psnr-target places fewer keyframes)\n",
                     bitrate_kbps, kbps(stats.bytes_total, stats.frames, settings));
      }
    }
  } catch (const std::exception& e) {
    std::fprintf(stderr, "mmenc: %s\n", e.what());
    return 1;
  }
  return 0;
}
