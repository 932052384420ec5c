// mmplan: which frames to render (issue 18 "render less"). From every frame's
// camera and depth (a cheap depth-only pass) it names the keyframes to render
// in full and predicts, per in-between, the pixels neither neighbouring
// keyframe sees; those are all that remain to render.
#include <unistd.h>

#include <CLI/CLI.hpp>
#include <chrono>
#include <cstdio>
#include <exception>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>

#include "common/cli_util.h"
#include "input/sequence_reader.h"
#include "mm/encoder/render_planner.h"

namespace {

namespace fs = std::filesystem;

struct Options {
  std::string input, output;
  mm::enc::RenderPlanSettings settings;
  bool quiet = false;
};

// The exit status if parsing ends the program (--help, a bad option: 2).
std::optional<int> parse_options(int argc, char** argv, Options& o) {
  CLI::App app{
      "mmplan: plan the renders of a camera move from its cameras and depth alone. Names the keyframes to "
      "render in full (so that the frames between can be morphed from them) and predicts, per in-between, "
      "the pixels that neither neighbouring keyframe sees: each arc costs one full keyframe plus those, and "
      "the keyframes are chosen to render the fewest pixels per frame. Every frame needs its depth "
      "(depth_file_path; mmscene --depth-only renders that alone). Prints a summary and a line "
      "'keyframes: 0,9,...' (the list mmenc --keyframes takes).",
      "mmplan"};
  app.add_option("input", o.input, "transforms.json of the sequence (every frame with depth_file_path)")
      ->required();
  app.add_option("-o,--output", o.output,
                 "Write the plan as JSON: frames, width, height, keyframes, unseen_pixels (per frame), "
                 "pixels_to_render, pixels_if_every_frame, share");
  app.add_option("--max-keyint", o.settings.max_keyint,
                 "Longest arc, frames (frames of a camera standing still at its start do not count)")
      ->capture_default_str()
      ->check(CLI::Range(1, 1 << 20));
  app.add_option("--depth-tolerance", o.settings.visibility.depth_tolerance,
                 "A keyframe sees a point where its depth matches the point's within this share of it")
      ->capture_default_str()
      ->check(CLI::Range(0.0, 1.0));
  app.add_option("--sample-step", o.settings.visibility.sample_step,
                 "Test one pixel per NxN block (faster by N^2; counts stay in pixels)")
      ->capture_default_str()
      ->check(CLI::Range(1, 1024));
  app.add_flag("-q,--quiet", o.quiet,
               "No progress bar or summary line (the keyframes line is still printed)");
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e) == 0 ? 0 : 2;
  }
  return std::nullopt;
}

nlohmann::json plan_json(const mm::input::SequenceInfo& seq, const mm::enc::RenderPlan& plan) {
  const std::size_t every = seq.frames.size() * std::size_t(seq.width) * std::size_t(seq.height);
  return {{"frames", seq.frames.size()},
          {"width", seq.width},
          {"height", seq.height},
          {"keyframes", plan.keyframes},
          {"unseen_pixels", plan.unseen},
          {"pixels_to_render", plan.pixels_to_render},
          {"pixels_if_every_frame", every},
          {"share", double(plan.pixels_to_render) / double(every)},
          {"visibility_passes", plan.visibility_passes}};
}

// Writes `text` to a temporary name beside `path`, then renames it: a reader
// never sees half a plan. False, with the message printed, on failure.
bool write_atomically(const fs::path& path, const std::string& text) {
  const fs::path tmp = path.string() + ".tmp" + std::to_string(getpid());
  {
    std::ofstream out(tmp, std::ios::binary);
    out << text;
    out.close();
    if (!out) {
      std::fprintf(stderr, "mmplan: %s: cannot write (through %s)\n", path.string().c_str(),
                   tmp.string().c_str());
      std::error_code ignored;
      fs::remove(tmp, ignored);
      return false;
    }
  }
  std::error_code ec;
  fs::rename(tmp, path, ec);
  if (ec) {
    std::fprintf(stderr, "mmplan: %s: cannot rename to %s: %s\n", tmp.string().c_str(), path.string().c_str(),
                 ec.message().c_str());
    fs::remove(tmp, ec);
    return false;
  }
  return true;
}

// False, with the message printed, unless every frame names its depth.
bool check_depth(const Options& o, const mm::input::SequenceInfo& seq) {
  for (std::size_t i = 0; i < seq.frames.size(); ++i) {
    if (!seq.frames[i].depth_path.empty()) continue;
    std::fprintf(stderr,
                 "mmplan: %s: frame %zu has no depth (no \"depth_file_path\"): the planner needs every "
                 "frame's depth; render a depth pass first, e.g. mmscene --depth-only\n",
                 o.input.c_str(), i);
    return false;
  }
  return true;
}

void print_summary(const Options& o, const mm::input::SequenceInfo& seq, const mm::enc::RenderPlan& plan,
                   double seconds) {
  const std::size_t every = seq.frames.size() * std::size_t(seq.width) * std::size_t(seq.height);
  std::size_t unseen = 0;
  for (std::size_t u : plan.unseen) unseen += u;
  if (!o.quiet)
    std::printf(
        "mmplan: %zu frames of %dx%d: %zu keyframes + %zu unseen pixels of in-betweens = %zu of %zu pixels "
        "to render (%.1f%%), %zu visibility passes, %.2f s\n",
        seq.frames.size(), seq.width, seq.height, plan.keyframes.size(), unseen, plan.pixels_to_render, every,
        100.0 * double(plan.pixels_to_render) / double(every), plan.visibility_passes, seconds);
  std::string list;
  for (std::size_t k : plan.keyframes) list += (list.empty() ? "" : ",") + std::to_string(k);
  std::printf("keyframes: %s\n", list.c_str());
}

int plan(const Options& o) {
  mm::input::SequenceInfo seq;
  mm::enc::RenderPlan result;
  const auto start = std::chrono::steady_clock::now();
  try {
    seq = mm::input::read_sequence(o.input);
    if (!check_depth(o, seq)) return 2;
    mm::cli::Progress bar("mmplan", !o.quiet && isatty(STDERR_FILENO) != 0);
    result = mm::enc::plan_renders(
        seq.frames.size(), seq.width, seq.height, [&](std::size_t i) { return seq.frames[i].camera; },
        [&](std::size_t i) { return mm::input::load_depth(seq, i); }, o.settings,
        [&](std::size_t done, std::size_t total) { bar.update(int(done), int(total)); });
  } catch (const mm::input::InputError& e) {
    std::fprintf(stderr, "mmplan: %s\n", e.what());  // names the file and frame
    return 2;
  } catch (const std::invalid_argument& e) {
    std::fprintf(stderr, "mmplan: %s: %s\n", o.input.c_str(), e.what());
    return 2;
  }
  const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  if (!o.output.empty() && !write_atomically(o.output, plan_json(seq, result).dump(2) + "\n")) return 1;
  print_summary(o, seq, result, seconds);
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  Options options;
  if (const auto exit_status = parse_options(argc, argv, options)) return *exit_status;
  try {
    return plan(options);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "mmplan: %s: %s\n", options.input.c_str(), e.what());
    return 1;
  }
}
