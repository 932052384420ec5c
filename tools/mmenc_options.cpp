#include "mmenc_options.h"

#include <CLI/CLI.hpp>
#include <cstdio>
#include <exception>
#include <stdexcept>

namespace mm::cli {
namespace {

// The options as typed, before they become SequenceSettings.
struct Raw {
  std::string fps_text = "30", keyint_text = "auto", motion = "planar", quadtree = "threshold";
  int quality = 80, speed = 6, max_block = 32, geometry_block = 128, max_keyint = 64, intra_every = 8;
  double psnr_target = 35.0, psnr_drop = 4.0, threshold = 1.0, quadratic_tolerance = 0.25;
  double patch_lambda = 1.0, map_lambda = 1.0, residual_lambda = 1.0;
  bool lossless = false, nearest = false, no_quadratic = false, patches = false, patch_any_tile = false;
  bool alpha = false, residuals = true;
};

// The options are added in the order --help lists them.
void add_placement_options(CLI::App& app, MmencOptions& o, Raw& r) {
  app.add_option("input", o.input, "transforms.json of the sequence")->required();
  app.add_option("-o,--output", o.output, "Output stream (.mmv)")->required();
  app.add_option("--keyint", r.keyint_text,
                 "Frames from one keyframe to the next; auto: a keyframe only where the in-betweens "
                 "would fall below --psnr-target; rd: where a keyframe costs less per frame than a longer "
                 "arc (bits plus error at the keyframe codec's exchange rate)")
      ->capture_default_str();
  app.add_option(
         "--psnr-target", r.psnr_target,
         "With --keyint auto: the worst in-between's PSNR to keep, dB, where interpolation can reach it. "
         "Given without --quality or --bitrate (and with lossy keyframes): also the stream's target, the "
         "lowest --quality whose whole stream reaches this RGB PSNR")
      ->capture_default_str()
      ->check(CLI::Range(0.0, 100.0));
  app.add_option("--psnr-drop", r.psnr_drop,
                 "With --keyint auto: where --psnr-target is out of reach, how far below the shortest arc's "
                 "quality an arc may fall, dB")
      ->capture_default_str()
      ->check(CLI::Range(0.0, 100.0));
  app.add_option("--max-keyint", r.max_keyint, "With --keyint auto: the longest arc, frames")
      ->capture_default_str()
      ->check(CLI::Range(1, 1 << 20));
}

void add_block_and_keyframe_options(CLI::App& app, MmencOptions& o, Raw& r) {
  app.add_option("--threshold", r.threshold,
                 "Quadtree threshold, px: with --motion planar the largest distance of a pixel from its "
                 "exact position in any camera its keyframe serves; otherwise the largest offset spread "
                 "in a block")
      ->capture_default_str()
      ->check(CLI::Range(0.0, 1000.0));
  app.add_option("--max-block", r.max_block,
                 "Largest block side of the per-arc block lists (power of two, 1..256)")
      ->capture_default_str();
  app.add_option("--geometry-block", r.geometry_block,
                 "Largest block side of a keyframe's geometry with --motion planar (power of two, 1..256)")
      ->capture_default_str();
  app.add_flag("--lossless", r.lossless, "Lossless keyframes (MED prediction + zstd)");
  app.add_option("--quality", r.quality, "Lossy keyframe quality, 0..100 (AV1 intra)")
      ->capture_default_str()
      ->check(CLI::Range(0, 100));
  app.add_option("--bitrate", o.bitrate_kbps,
                 "Size target, kbit/s at the frame rate: keyframes placed as for --psnr-target, then the "
                 "highest --quality whose stream fits")
      ->check(CLI::PositiveNumber);
  app.add_option("--intra-every", r.intra_every,
                 "With --motion planar: at least every Nth keyframe is coded intra; the others may be coded "
                 "against the previous keyframe drawn to their camera (predicted keyframes, bitstream 2.2), "
                 "so a seek decodes at most N keyframes per source. 1: every keyframe intra")
      ->capture_default_str()
      ->check(CLI::Range(1, 64));
  app.add_option("--speed", r.speed, "AV1 encoder speed (libaom cpu-used), 0..9")
      ->capture_default_str()
      ->check(CLI::Range(0, 9));
}

// In --help order: trajectories, motion, sent pixels, then quadtree splitting and resampling.
void add_motion_and_patch_options(CLI::App& app, Raw& r) {
  app.add_option("--quadratic-tolerance", r.quadratic_tolerance,
                 "Add a quadratic term where the linear trajectory misses by more than this, px")
      ->capture_default_str();
  app.add_flag("--no-quadratic", r.no_quadratic, "Linear trajectories only (the paper's model)");
  app.add_option("--motion", r.motion,
                 "Block motion: planar (version 2.0: one geometry per keyframe, planar blocks drawn with "
                 "their exact motion), trajectory (linear/quadratic in t, the paper), projective (exact "
                 "reprojection of each block's anchor, rotation removed), or auto (trajectory or projective, "
                 "whichever is closer per arc); all but planar write version 1.x streams")
      ->capture_default_str()
      ->check(CLI::IsMember({"planar", "auto", "trajectory", "projective"}));
  app.add_flag("--patches,!--no-patches", r.patches,
               "Send pixels of in-betweens where the hole fill misses by more than they cost (off by "
               "default: on the museum paths they cost more rate than they give PSNR, see the README)");
  app.add_option(
         "--patch-lambda", r.patch_lambda,
         "Price of sent pixels relative to the keyframe codec's rate-distortion slope (higher: fewer)")
      ->capture_default_str()
      ->check(CLI::Range(0.0, 1e6));
  app.add_flag("--residuals,!--no-residuals", r.residuals,
               "With --motion planar and lossy keyframes: code each in-between's error against its "
               "synthesis with the keyframe codec where it saves more squared error than it costs "
               "(frame residuals, bitstream 2.2; on by default)");
  app.add_option("--residual-lambda", r.residual_lambda,
                 "Price of frame residuals relative to the keyframe codec's rate-distortion slope (higher: "
                 "fewer and coarser)")
      ->capture_default_str()
      ->check(CLI::Range(0.0, 1e6));
  app.add_flag("--patch-any-tile", r.patch_any_tile,
               "Let sent tiles correct any region interpolation gets wrong, not only holes");
  app.add_option("--quadtree", r.quadtree,
                 "Block splitting: threshold (split while a block's offsets spread more than --threshold) "
                 "or rd (split where the error saved is worth the bits, at the keyframe codec's rate)")
      ->capture_default_str()
      ->check(CLI::IsMember({"threshold", "rd"}));
  app.add_option("--map-lambda", r.map_lambda,
                 "With --quadtree rd: price of block bits (higher: fewer blocks)")
      ->capture_default_str()
      ->check(CLI::Range(0.0, 1e6));
  app.add_flag("--nearest", r.nearest, "Nearest-pixel block copies instead of 1/16 px bilinear");
}

// --jobs and its segments (mmenc_jobs.h).
void add_segment_options(CLI::App& app, MmencOptions& o) {
  app.add_option("--jobs", o.jobs,
                 "Encode closed segments N at a time in parallel and join them as mmcat does (the same bytes "
                 "as the segments encoded one by one with --frames and joined with mmcat)")
      ->check(CLI::Range(1, 1024));
  app.add_option("--segments", o.segments,
                 "With --jobs or --print-segments: at most this many segments (default: as many as --jobs)")
      ->check(CLI::Range(1, 1 << 20));
  app.add_option("--segment-min", o.segment_min,
                 "Shortest segment, frames (default: 3 keyframe spacings: --keyint N, or --max-keyint with "
                 "--keyint auto or rd); with --keyint N segments start on multiples of N")
      ->check(CLI::Range(1, 1 << 30));
  app.add_flag("--print-segments", o.print_segments,
               "Print the segments' frame ranges, A:B one a line, and stop (what --jobs would encode)");
}

// Frames that were not rendered (no file_path): what to render for them.
void add_render_less_options(CLI::App& app, MmencOptions& o) {
  mm::enc::SequenceSettings& s = o.settings;
  app.add_option("--keyframes", o.keyframes_text,
                 "The keyframes, e.g. 0,9,17,30 or 0-3,8 (input frame numbers, first and last included; "
                 "mmplan names them). Default with frames that were not rendered (no file_path): the "
                 "rendered frames");
  app.add_option("--write-masks", o.masks_dir,
                 "DIR: for each in-between that was not rendered, DIR/frame_NNNNN.png (255 = render this "
                 "pixel: morphing cannot make it) and DIR/masks.json with the counts; mmscene --pixels "
                 "renders them");
  app.add_option("--disagreement", s.disagreement_levels,
                 "With --write-masks: a pixel both keyframes see is missing where they differ by more than "
                 "this, in levels of some channel (view-dependent shading)")
      ->capture_default_str()
      ->check(CLI::Range(0, 255));
  app.add_option("--sent-pixels", o.sent_pixels_dir,
                 "DIR of RGBA PNGs DIR/frame_NNNNN.png (alpha 255 = rendered) for frames that were not "
                 "rendered: those pixels are sent, lossless or coded, whichever costs less");
  app.add_flag("--exact-sent-pixels", s.exact_sent_pixels, "Send the --sent-pixels without loss, always");
}

void add_sequence_options(CLI::App& app, MmencOptions& o, Raw& r) {
  app.add_option("--fps", r.fps_text, "Frame rate, N or N/D")->capture_default_str();
  app.add_option("--stats", o.stats_path, "Write statistics (sizes by part, blocks) as JSON");
  app.add_option("--lattice-step", o.lattice_step,
                 "For a lattice of viewpoints (every frame has lattice_index): nodes every N positions, "
                 "each cell of nodes two triangles")
      ->capture_default_str()
      ->check(CLI::Range(1, 1 << 16));
  app.add_flag("--no-lattice", o.no_lattice, "Encode a lattice's frames as one sequence instead");
  app.add_option("--frames", o.frames_text,
                 "Encode only frames A:B (inclusive) as a closed segment; join segments with mmcat");
  app.add_flag("--alpha", r.alpha,
               "A sprite (paper 4.4): the images' alpha channel says which pixels are the object (alpha 0: "
               "not); the stream has alpha, carries only the object's pixels and fills no holes");
  app.add_flag("-q,--quiet", o.quiet, "No progress bar or summary");
  add_segment_options(app, o);
}

// --fps and --keyint into `s`. False, with the message printed, if either is malformed.
bool parse_rates(const Raw& r, mm::enc::SequenceSettings& s) {
  unsigned num = 0, den = 1;
  if (std::sscanf(r.fps_text.c_str(), "%u/%u", &num, &den) < 1 || num == 0 || den == 0) {
    std::fprintf(stderr, "mmenc: --fps '%s' is not N or N/D\n", r.fps_text.c_str());
    return false;
  }
  s.fps_num = num;
  s.fps_den = den;
  if (r.keyint_text == "auto" || r.keyint_text == "rd") {
    s.adaptive_keyframes = true;
    s.rd_keyframes = r.keyint_text == "rd";
    return true;
  }
  try {
    std::size_t used = 0;
    s.keyint = std::stoi(r.keyint_text, &used);
    if (used != r.keyint_text.size() || s.keyint < 1) throw std::invalid_argument("keyint");
  } catch (const std::exception&) {
    std::fprintf(stderr, "mmenc: --keyint '%s' is not a positive number, auto or rd\n",
                 r.keyint_text.c_str());
    return false;
  }
  return true;
}

void fill_settings(const Raw& r, mm::enc::SequenceSettings& settings) {
  settings.psnr_target = r.psnr_target;
  settings.psnr_drop = r.psnr_drop;
  settings.max_keyint = r.max_keyint;
  settings.arc.threshold_px = r.threshold;
  settings.arc.allow_quadratic = !r.no_quadratic;
  settings.arc.quadratic_tolerance_px = r.quadratic_tolerance;
  settings.planar_geometry = r.motion == "planar";
  settings.arc.motion_model = r.motion == "auto" || r.motion == "planar" ? -1
                              : r.motion == "projective"                 ? 1
                                                                         : 0;
  settings.arc.max_block_log2 = 0;
  while ((1 << settings.arc.max_block_log2) < r.max_block) ++settings.arc.max_block_log2;
  settings.geometry_max_block_log2 = 0;
  while ((1 << settings.geometry_max_block_log2) < r.geometry_block) ++settings.geometry_max_block_log2;
  settings.keyframe.lossless = r.lossless;
  settings.keyframe.quality = r.quality;
  settings.keyframe.speed = r.speed;
  settings.intra_every = r.intra_every;
  settings.frame_residuals = r.residuals && settings.planar_geometry;
  settings.residual_lambda = r.residual_lambda;
  settings.bilinear = !r.nearest;
  settings.hole_patches = r.patches;
  settings.rd_quadtree = r.quadtree == "rd";
  settings.map_lambda = r.map_lambda;
  settings.patch_lambda = r.patch_lambda;
  settings.patch_any_tile = r.patch_any_tile;
  settings.alpha = r.alpha;
}

}  // namespace

std::optional<int> parse_mmenc_options(int argc, char** argv, MmencOptions& options) {
  CLI::App app{
      "mmenc: encode a rendered camera move (transforms.json + colour + depth) into a morph-map stream",
      "mmenc"};
  Raw r;
  add_placement_options(app, options, r);
  add_block_and_keyframe_options(app, options, r);
  add_motion_and_patch_options(app, r);
  add_sequence_options(app, options, r);
  add_render_less_options(app, options);
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e);
  }
  if (r.geometry_block < 1 || r.geometry_block > 256 || (r.geometry_block & (r.geometry_block - 1))) {
    std::fprintf(stderr, "mmenc: --geometry-block %d is not a power of two in 1..256\n", r.geometry_block);
    return 2;
  }
  if (r.max_block < 1 || r.max_block > 256 || (r.max_block & (r.max_block - 1))) {
    std::fprintf(stderr, "mmenc: --max-block %d is not a power of two in 1..256\n", r.max_block);
    return 2;
  }
  if (!parse_rates(r, options.settings)) return 2;
  fill_settings(r, options.settings);
  // A PSNR the user asked for and no quality or size: aim the quality at it.
  if (app.count("--psnr-target") && !app.count("--quality") && !app.count("--bitrate") && !r.lossless &&
      !r.alpha)
    options.settings.target_psnr = r.psnr_target;
  if ((options.jobs > 0 || options.print_segments) && !options.frames_text.empty()) {
    std::fprintf(stderr, "mmenc: --jobs and --print-segments make their own segments; drop --frames\n");
    return 2;
  }
  if ((options.segments > 0 || options.segment_min > 0) && options.jobs == 0 && !options.print_segments) {
    std::fprintf(stderr, "mmenc: --segments and --segment-min need --jobs or --print-segments\n");
    return 2;
  }
  if ((options.jobs > 0 || options.print_segments) &&
      !(options.keyframes_text.empty() && options.masks_dir.empty() && options.sent_pixels_dir.empty())) {
    std::fprintf(stderr, "mmenc: --keyframes, --write-masks and --sent-pixels do not work with --jobs yet\n");
    return 2;
  }
  if (r.alpha && r.patches) {
    std::fprintf(stderr,
                 "mmenc: --alpha and --patches do not go together (a sprite's holes are transparent)\n");
    return 2;
  }
  return std::nullopt;
}

}  // namespace mm::cli
