// mmplay: a small player for morph-map streams, written against the public C
// API alone (<mmdec/mmdec.h>, linked to libmmdec.so) and SDL2: what a player
// that embeds the library needs, and no more.
//
// It plays the coded frames at the stream's frame rate; dragging the mouse
// sideways moves the viewpoint continuously along the camera path, between
// and through the keyframes (the "virtual hologram"): a position between two
// coded frames of a face is shown as the face's view synthesised at the t in
// between (mmdec_synthesize), a position on a coded frame as that frame.
//
// Keys: space pause/play, left/right step one frame, home/end first/last
// frame, q or escape quit. The window title names what is shown: "frame K of
// N" for a coded frame, "view F:T/65536" for a view synthesised from face F.
//
// Walkthrough (--walk, or tab toggles it): a free camera, shown as
// mmdec_synthesize_camera's view of it. It starts at frame 0's camera of
// --cameras FILE (the scene's transforms.json; the C API does not expose the
// node cameras), else at a default (fx = fy = width, centred principal
// point, identity pose). W/S or up/down move along the view direction, A/D or
// left/right strafe, Q/E down/up along world +Y, each press by --step (held:
// by --step a frame), a drag turns (yaw about +Y, pitch about the camera's x,
// --turn degrees a pixel), home goes back to the start, escape quits. The
// title gives the move count, the face and weights that served the view,
// its distance, and the time the view took against the frame budget.
#define SDL_MAIN_HANDLED
#include <SDL.h>
#include <mmdec/mmdec.h>

#include "mmplay_walk.h"

#include <CLI/CLI.hpp>
#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <map>
#include <optional>
#include <string>
#include <vector>

namespace {

constexpr std::uint32_t kTOne = 65536;  // t = 1 in the API's 1/65536 units

// What is on screen: a coded frame, or the view of a face at t.
struct View {
  bool synthesized = false;
  std::uint32_t frame = 0;        // a coded frame
  std::uint32_t face = 0, t = 0;  // a synthesised view
  bool operator==(const View&) const = default;
};

bool read_file(const std::string& path, std::vector<std::uint8_t>& out, std::string& error) {
  std::FILE* f = std::fopen(path.c_str(), "rb");
  if (!f) return error = std::strerror(errno), false;
  std::uint8_t buffer[65536];
  std::size_t n;
  while ((n = std::fread(buffer, 1, sizeof buffer, f)) > 0) out.insert(out.end(), buffer, buffer + n);
  const bool failed = std::ferror(f) != 0;
  std::fclose(f);
  if (failed) return error = "read error", false;
  return true;
}

class Stream {
 public:
  Stream() = default;
  Stream(const Stream&) = delete;
  Stream& operator=(const Stream&) = delete;
  ~Stream() { mmdec_close(&ctx_); }

  bool open(const std::string& path, int threads, std::string& error) {
    std::vector<std::uint8_t> bytes;
    if (!read_file(path, bytes, error)) return false;
    MmdecSettings settings;
    mmdec_default_settings(&settings);
    settings.n_threads = threads;
    if (const int r = mmdec_open(&ctx_, bytes.data(), bytes.size(), &settings); r < 0) {
      error = ctx_ && *mmdec_last_error(ctx_) ? mmdec_last_error(ctx_) : mmdec_error_string(r);
      return false;
    }
    mmdec_get_info(ctx_, &info_);
    if (info_.frame_count == 0) return error = "the stream holds no frames", false;
    frames_.resize(info_.frame_count);
    for (std::uint32_t i = 0; i < info_.frame_count; ++i) mmdec_get_frame_info(ctx_, i, &frames_[i]);
    // Along a run of frames of one face, t rises (the face's first source is
    // the earlier keyframe, as mmenc writes them) or falls; a run whose t
    // does not change counts as rising.
    direction_.assign(info_.frame_count, 1);
    for (std::uint32_t i = 0; i < info_.frame_count;) {
      std::uint32_t end = i + 1;
      if (frames_[i].kind == MMDEC_FRAME_FACE) {
        while (end < info_.frame_count && frames_[end].kind == MMDEC_FRAME_FACE &&
               frames_[end].ref_id == frames_[i].ref_id)
          ++end;
        const int dir = frames_[end - 1].t < frames_[i].t ? -1 : 1;
        std::fill(direction_.begin() + i, direction_.begin() + end, dir);
      }
      i = end;
    }
    return true;
  }

  const MmdecStreamInfo& info() const { return info_; }
  MmdecContext* ctx() const { return ctx_; }
  std::uint32_t last_frame() const { return info_.frame_count - 1; }

  // The view at path position p in [0, last_frame()]: on a coded frame (p
  // within 1/65536 of a frame of an integer) that frame; between two frames
  // of one face, or between a keyframe and a frame of a face next to it, the
  // face's view at the t that far between theirs; elsewhere (two keyframes in
  // a row, two faces meeting) the nearer frame.
  View view_at(double p) const {
    p = std::clamp(p, 0.0, double(last_frame()));
    const double whole = std::floor(p);
    auto k = std::uint32_t(whole);
    const auto frac = std::uint32_t(std::lround((p - whole) * kTOne));
    if (frac == kTOne) ++k;
    if (frac == 0 || frac == kTOne || k >= last_frame()) return coded(std::min(k, last_frame()));
    const MmdecFrameInfo& a = frames_[k];
    const MmdecFrameInfo& b = frames_[k + 1];
    std::int64_t ta = 0, tb = 0;
    std::uint32_t face = 0;
    if (a.kind == MMDEC_FRAME_FACE && b.kind == MMDEC_FRAME_FACE && a.ref_id == b.ref_id) {
      face = a.ref_id, ta = a.t, tb = b.t;
    } else if (a.kind == MMDEC_FRAME_NODE && b.kind == MMDEC_FRAME_FACE) {
      face = b.ref_id, tb = b.t, ta = direction_[k + 1] > 0 ? 0 : kTOne;
    } else if (a.kind == MMDEC_FRAME_FACE && b.kind == MMDEC_FRAME_NODE) {
      face = a.ref_id, ta = a.t, tb = direction_[k] > 0 ? kTOne : 0;
    } else {
      return coded(frac < kTOne / 2 ? k : k + 1);
    }
    const std::int64_t d = (tb - ta) * std::int64_t(frac);
    const std::int64_t t = ta + (d >= 0 ? (d + kTOne / 2) >> 16 : -((-d + kTOne / 2) >> 16));
    return View{true, 0, face, std::uint32_t(t)};
  }

  bool decode(const View& v, MmdecPicture& pic, std::string& error) {
    const int r =
        v.synthesized ? mmdec_synthesize(ctx_, v.face, v.t, &pic) : mmdec_decode_frame(ctx_, v.frame, &pic);
    if (r < 0) return error = mmdec_last_error(ctx_), false;
    return true;
  }

  std::string describe(const View& v) const {
    char text[160];
    if (v.synthesized) {
      std::snprintf(text, sizeof text, "view %u:%u/65536 (t %.4f)", v.face, v.t, double(v.t) / kTOne);
    } else {
      const MmdecFrameInfo& f = frames_[v.frame];
      if (f.kind == MMDEC_FRAME_NODE)
        std::snprintf(text, sizeof text, "frame %u of %u (keyframe %u)", v.frame, info_.frame_count,
                      f.ref_id);
      else
        std::snprintf(text, sizeof text, "frame %u of %u (face %u at t %.4f)", v.frame, info_.frame_count,
                      f.ref_id, double(f.t) / kTOne);
    }
    return text;
  }

 private:
  static View coded(std::uint32_t frame) { return View{false, frame, 0, 0}; }

  MmdecContext* ctx_ = nullptr;
  MmdecStreamInfo info_{};
  std::vector<MmdecFrameInfo> frames_;
  std::vector<int> direction_;  // per frame of a face: +1 if t rises along its run
};

// Writes an SDL surface as binary PPM (P6).
bool write_ppm(SDL_Surface* surface, const std::string& path) {
  SDL_Surface* rgb = SDL_ConvertSurfaceFormat(surface, SDL_PIXELFORMAT_RGB24, 0);
  if (!rgb) return false;
  std::FILE* f = std::fopen(path.c_str(), "wb");
  bool ok = f != nullptr;
  if (ok) {
    std::fprintf(f, "P6\n%d %d\n255\n", rgb->w, rgb->h);
    SDL_LockSurface(rgb);
    for (int y = 0; y < rgb->h && ok; ++y)
      ok = std::fwrite(static_cast<const std::uint8_t*>(rgb->pixels) + std::ptrdiff_t(y) * rgb->pitch, 3,
                       std::size_t(rgb->w), f) == std::size_t(rgb->w);
    SDL_UnlockSurface(rgb);
    ok = std::fclose(f) == 0 && ok;
  }
  SDL_FreeSurface(rgb);
  return ok;
}

bool ends_with(const std::string& s, const std::string& suffix) {
  return s.size() >= suffix.size() && s.compare(s.size() - suffix.size(), suffix.size(), suffix) == 0;
}

class Player {
 public:
  Player(Stream& stream, std::string name, int scale)
      : stream_(stream), name_(std::move(name)), scale_(scale) {}
  Player(const Player&) = delete;
  Player& operator=(const Player&) = delete;
  ~Player() {
    if (window_) SDL_DestroyWindow(window_);
    SDL_Quit();
  }

  bool open_window(std::string& error) {
    // The window's own framebuffer (no GPU texture in between): the picture
    // reaches the screen as decoded, byte for byte.
    SDL_SetHint(SDL_HINT_FRAMEBUFFER_ACCELERATION, "0");
    if (SDL_Init(SDL_INIT_VIDEO) != 0) return error = SDL_GetError(), false;
    // With no display SDL falls back to drawing into memory: a player that
    // shows nothing. Only when asked to (SDL_VIDEODRIVER=offscreen).
    const std::string driver = SDL_GetCurrentVideoDriver() ? SDL_GetCurrentVideoDriver() : "";
    if ((driver == "offscreen" || driver == "dummy") && !SDL_getenv("SDL_VIDEODRIVER"))
      return error = "no display (DISPLAY is not set; SDL_VIDEODRIVER=offscreen draws into memory only)",
             false;
    const MmdecStreamInfo& info = stream_.info();
    window_ = SDL_CreateWindow("mmplay", SDL_WINDOWPOS_UNDEFINED, SDL_WINDOWPOS_UNDEFINED,
                               int(info.width) * scale_, int(info.height) * scale_, SDL_WINDOW_SHOWN);
    if (!window_) return error = SDL_GetError(), false;
    return true;
  }

  // Shows `v`: decodes it, scales it by whole pixels, presents it, then
  // names it in the title (so that once the title says so, it is on screen).
  bool show(const View& v, const std::string& state, std::string& error) {
    if (!(have_shown_ && v == shown_)) {
      MmdecPicture pic;
      if (!stream_.decode(v, pic, error)) return false;
      const bool drawn = draw(pic, error);
      mmdec_picture_unref(&pic);
      if (!drawn) return false;
      shown_ = v;
      have_shown_ = true;
      shown_picture_ = true;
    }
    set_title("mmplay - " + name_ + " - " + stream_.describe(v) + (state.empty() ? "" : " - ") + state);
    return true;
  }

  // Shows a picture the caller decoded (the walkthrough's views), with
  // `text` after the file's name in the title.
  bool present(const MmdecPicture& pic, const std::string& text, std::string& error) {
    if (!draw(pic, error)) return false;
    have_shown_ = false;  // what show() would decode is no longer on screen
    shown_picture_ = true;
    set_title("mmplay - " + name_ + " - " + text);
    return true;
  }

  void set_title(const std::string& title) {
    if (title != title_) {
      SDL_SetWindowTitle(window_, title.c_str());
      title_ = title;
    }
  }

  // Presents the last picture again (after the window was exposed).
  void refresh() {
    if (!shown_picture_) return;
    SDL_Surface* dst = SDL_GetWindowSurface(window_);
    if (dst && dst->w == int(scaled_w_) && !scaled_.empty()) blit();
  }

  bool screenshot(const std::string& path, std::string& error) {
    SDL_Surface* surface = SDL_GetWindowSurface(window_);
    if (!surface) return error = SDL_GetError(), false;
    const bool ok =
        ends_with(path, ".bmp") ? SDL_SaveBMP(surface, path.c_str()) == 0 : write_ppm(surface, path);
    if (!ok) return error = path + ": cannot write", false;
    return true;
  }

  int window_width() const { return int(stream_.info().width) * scale_; }

 private:
  bool draw(const MmdecPicture& pic, std::string& error) {
    const auto s = std::size_t(scale_);
    scaled_w_ = pic.width * s;
    scaled_h_ = pic.height * s;
    scaled_.resize(scaled_w_ * scaled_h_ * 3);
    for (std::size_t y = 0; y < pic.height; ++y) {
      const std::uint8_t* src = pic.data + std::ptrdiff_t(y) * pic.stride;
      std::uint8_t* row = scaled_.data() + y * s * scaled_w_ * 3;
      for (std::size_t x = 0; x < pic.width; ++x)
        for (std::size_t r = 0; r < s; ++r) std::memcpy(row + (x * s + r) * 3, src + x * 3, 3);
      for (std::size_t r = 1; r < s; ++r) std::memcpy(row + r * scaled_w_ * 3, row, scaled_w_ * 3);
    }
    if (!blit()) return error = SDL_GetError(), false;
    return true;
  }

  bool blit() {
    SDL_Surface* dst = SDL_GetWindowSurface(window_);
    if (!dst) return false;
    SDL_Surface* src = SDL_CreateRGBSurfaceWithFormatFrom(scaled_.data(), int(scaled_w_), int(scaled_h_), 24,
                                                          int(scaled_w_ * 3), SDL_PIXELFORMAT_RGB24);
    if (!src) return false;
    const bool ok = SDL_BlitSurface(src, nullptr, dst, nullptr) == 0 && SDL_UpdateWindowSurface(window_) == 0;
    SDL_FreeSurface(src);
    return ok;
  }

  Stream& stream_;
  std::string name_;
  int scale_;
  SDL_Window* window_ = nullptr;
  std::vector<std::uint8_t> scaled_;
  std::size_t scaled_w_ = 0, scaled_h_ = 0;
  View shown_;
  bool have_shown_ = false;
  bool shown_picture_ = false;  // scaled_ holds what is on screen
  std::string title_;
};

std::optional<std::pair<std::uint32_t, double>> parse_view(const std::string& text) {
  const auto colon = text.find(':');
  if (colon == std::string::npos || colon == 0) return std::nullopt;
  try {
    std::size_t used = 0;
    const unsigned long face = std::stoul(text.substr(0, colon), &used);
    if (used != colon || face > UINT32_MAX) return std::nullopt;
    const std::string t_text = text.substr(colon + 1);
    const double t = std::stod(t_text, &used);
    if (used != t_text.size() || !(t >= 0.0 && t <= 1.0)) return std::nullopt;
    return std::make_pair(std::uint32_t(face), t);
  } catch (const std::exception&) {
    return std::nullopt;
  }
}

struct PlayOptions {
  std::string input, view_text, screenshot_path, cameras_path;
  bool loop = false, autoexit = false, start_paused = false, walk = false;
  double step = 0.05, turn_rate = 0.2;
  int threads = 2;
  std::optional<double> fps;
  std::optional<std::uint32_t> start, frame;
  int scale = 1;
};

// -1 when the options are good, else the exit status (--help: 0).
int parse_options(int argc, char** argv, PlayOptions& o) {
  CLI::App app{
      "mmplay: play a morph-map stream; drag the mouse sideways to move the viewpoint between keyframes\n"
      "keys: space pause/play, left/right step, home/end, q quit, tab walkthrough\n"
      "walkthrough: W/S or up/down forward/back, A/D or left/right strafe, Q/E down/up, drag to turn, "
      "home back to the start, escape quit",
      "mmplay"};
  app.add_option("input", o.input, "Stream (.mmv)")->required();
  app.add_flag("--loop", o.loop, "Start again after the last frame");
  app.add_flag("--autoexit", o.autoexit, "Quit after the last frame (without --loop)");
  app.add_option("--fps", o.fps, "Frame rate instead of the stream's")->check(CLI::PositiveNumber);
  app.add_option("--start", o.start, "Start playing at this frame");
  app.add_option("--frame", o.frame, "Show this frame, paused");
  app.add_option("--view", o.view_text, "Show the view of face FACE at T in [0, 1] (FACE:T), paused");
  app.add_flag("--paused", o.start_paused, "Start paused");
  app.add_flag("--walk", o.walk, "Start in the walkthrough: a free camera (tab toggles it)");
  app.add_option("--cameras", o.cameras_path,
                 "The scene's transforms.json: the walkthrough starts at its frame 0's camera "
                 "(default: fx = fy = width, centred, identity pose)");
  app.add_option("--step", o.step, "Walkthrough: scene units a key press (or a frame held) moves")
      ->check(CLI::PositiveNumber)
      ->capture_default_str();
  app.add_option("--turn", o.turn_rate, "Walkthrough: degrees a pixel dragged turns")
      ->check(CLI::PositiveNumber)
      ->capture_default_str();
  app.add_option("--threads", o.threads, "Decoder threads (MmdecSettings.n_threads, chosen at open)")
      ->check(CLI::Range(1, 256))
      ->capture_default_str();
  app.add_option("--scale", o.scale, "Show each pixel as N x N pixels")
      ->check(CLI::Range(1, 16))
      ->capture_default_str();
  app.add_option(
      "--screenshot", o.screenshot_path,
      "Write the window's contents once the first picture is shown (PPM, or BMP for *.bmp) and quit");
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e);
  }
  return -1;
}

// Everything that can be wrong with the stream or the options, reported
// before a window opens: -1 when all is well, else the exit status. A --view
// is decoded once here, so that a bad one fails now.
int check_start(const PlayOptions& o, Stream& stream, std::optional<View>& fixed_view, MmdecCamera& start) {
  std::string error;
  if (!stream.open(o.input, o.threads, error)) {
    std::fprintf(stderr, "mmplay: %s: %s\n", o.input.c_str(), error.c_str());
    return 1;
  }
  start = mmplay::default_camera(stream.info().width, stream.info().height);
  if (!o.cameras_path.empty() &&
      !mmplay::read_start_camera(o.cameras_path, stream.info().width, stream.info().height, start, error)) {
    std::fprintf(stderr, "mmplay: --cameras %s\n", error.c_str());
    return 2;
  }
  for (const auto& [name, value] : {std::pair{"--start", o.start}, std::pair{"--frame", o.frame}})
    if (value && *value > stream.last_frame()) {
      std::fprintf(stderr, "mmplay: %s %u is past the last frame of %s (%u)\n", name, *value, o.input.c_str(),
                   stream.last_frame());
      return 2;
    }
  if (o.view_text.empty()) return -1;
  const auto parsed = parse_view(o.view_text);
  if (!parsed) {
    std::fprintf(stderr, "mmplay: --view '%s' is not FACE:T with T in [0, 1]\n", o.view_text.c_str());
    return 2;
  }
  const View v{true, 0, parsed->first, std::uint32_t(std::lround(parsed->second * kTOne))};
  MmdecPicture pic;
  if (!stream.decode(v, pic, error)) {
    std::fprintf(stderr, "mmplay: %s: %s\n", o.input.c_str(), error.c_str());
    return 1;
  }
  mmdec_picture_unref(&pic);
  fixed_view = v;
  return -1;
}

// Where playback is along the path and how the user moves it: keys step and
// pause, a drag moves the viewpoint continuously (the window's width spans
// the whole path), time advances one coded frame per period.
class Playback {
 public:
  Playback(const PlayOptions& o, const Stream& stream, std::optional<View> fixed_view)
      : options_(o),
        last_(stream.last_frame()),
        fixed_(fixed_view.has_value()),
        fixed_view_(fixed_view.value_or(View{})),
        pos_(o.frame   ? *o.frame
             : o.start ? *o.start
                       : 0),
        paused_(o.frame || fixed_ || o.start_paused),
        period_(1.0 / frame_rate(o, stream.info())),
        next_frame_(now() + period_) {}

  View view(const Stream& stream) const { return fixed_ ? fixed_view_ : stream.view_at(pos_); }
  bool paused() const { return paused_; }
  bool running() const { return running_; }

  // Polls rather than waiting in SDL_WaitEventTimeout(): on X11, SDL 2.26
  // wakes a waiting loop with an event sent to the window over a second
  // connection, and on quitting one reached the server after the window
  // was destroyed (a fatal BadWindow, seen under Xvfb).
  void wait_for_events() const {
    int sleep_ms = 10;
    if (!paused_) sleep_ms = std::clamp(int(std::ceil((next_frame_ - now()) * 1000.0)), 0, 10);
    if (!SDL_HasEvents(SDL_FIRSTEVENT, SDL_LASTEVENT)) {
      SDL_PumpEvents();
      if (!SDL_HasEvents(SDL_FIRSTEVENT, SDL_LASTEVENT)) SDL_Delay(Uint32(sleep_ms));
    }
  }

  void handle(const SDL_Event& e, Player& player) {
    switch (e.type) {
      case SDL_QUIT: running_ = false; break;
      case SDL_WINDOWEVENT:
        if (e.window.event == SDL_WINDOWEVENT_EXPOSED) player.refresh();
        break;
      case SDL_KEYDOWN: key(e.key.keysym.sym); break;
      case SDL_MOUSEBUTTONDOWN:
        if (e.button.button == SDL_BUTTON_LEFT) {
          dragging_ = true;
          drag_x0_ = e.button.x;
          drag_p0_ = pos_;
          paused_ = true;
          fixed_ = false;
        }
        break;
      case SDL_MOUSEMOTION:
        if (dragging_)
          pos_ = std::clamp(drag_p0_ + double(e.motion.x - drag_x0_) * last_ / player.window_width(), 0.0,
                            double(last_));
        break;
      case SDL_MOUSEBUTTONUP:
        if (e.button.button == SDL_BUTTON_LEFT) dragging_ = false;
        break;
      default: break;
    }
  }

  // The next coded frame once its time has come; at the end: loop, quit or
  // pause.
  void advance() {
    if (!running_ || paused_ || now() < next_frame_) return;
    if (pos_ >= last_) {
      if (options_.loop)
        pos_ = 0;
      else if (options_.autoexit)
        running_ = false;
      else
        paused_ = true;
    } else {
      pos_ = std::floor(pos_) + 1;
    }
    next_frame_ += period_;
    if (next_frame_ < now()) next_frame_ = now() + period_;  // late: no burst to catch up
  }

 private:
  static double now() { return double(SDL_GetPerformanceCounter()) / double(SDL_GetPerformanceFrequency()); }
  static double frame_rate(const PlayOptions& o, const MmdecStreamInfo& info) {
    if (o.fps) return *o.fps;
    return info.frame_rate_num && info.frame_rate_den ? double(info.frame_rate_num) / info.frame_rate_den
                                                      : 30.0;
  }

  void key(SDL_Keycode k) {
    if (k == SDLK_q || k == SDLK_ESCAPE) {
      running_ = false;
    } else if (k == SDLK_SPACE) {
      paused_ = !paused_;
      if (!paused_) {
        if (!fixed_ && pos_ >= last_) pos_ = 0;  // play again from the start
        pos_ = std::floor(pos_);
        next_frame_ = now() + period_;
      }
      fixed_ = false;
    } else if (k == SDLK_RIGHT || k == SDLK_LEFT || k == SDLK_HOME || k == SDLK_END) {
      paused_ = true;
      if (!fixed_) {
        if (k == SDLK_RIGHT) pos_ = std::min(double(last_), std::floor(pos_) + 1);
        if (k == SDLK_LEFT) pos_ = std::max(0.0, std::ceil(pos_) - 1);
      }
      if (k == SDLK_HOME) pos_ = 0;
      if (k == SDLK_END) pos_ = last_;
      fixed_ = false;
    }
  }

  const PlayOptions& options_;
  const std::uint32_t last_;
  bool fixed_;  // a --view, shown until the first key or drag
  View fixed_view_;
  double pos_;
  bool paused_, running_ = true, dragging_ = false;
  int drag_x0_ = 0;
  double drag_p0_ = 0;
  const double period_;
  double next_frame_;
};

// The walkthrough: a free camera moved by keys and drags, shown as
// mmdec_synthesize_camera's view. A view is synthesised on every frame in
// which the camera moved; the title keeps the last one's time against the
// frame budget (1 / --fps, default 1/30 s). The C API offers no per-view
// speed switch (the thread count is fixed at open: --threads), so a view
// over budget is reported ("over budget"), not degraded.
class Walk {
 public:
  Walk(const PlayOptions& o, const MmdecCamera& start)
      : options_(o), start_(start), camera_(start), period_(1.0 / o.fps.value_or(30.0)) {}

  bool active() const { return active_; }
  void set_active(bool on) {
    active_ = on;
    dirty_ = true;
    held_.clear();
    dragging_ = false;
  }
  bool running() const { return running_; }

  void wait_for_frame() {
    const double wait = next_frame_ - now();
    if (wait > 0 && !SDL_HasEvents(SDL_FIRSTEVENT, SDL_LASTEVENT)) {
      SDL_PumpEvents();
      if (!SDL_HasEvents(SDL_FIRSTEVENT, SDL_LASTEVENT)) SDL_Delay(Uint32(std::min(10.0, wait * 1000.0)));
    }
  }

  // Returns true when the event toggles the walkthrough off.
  bool handle(const SDL_Event& e, Player& player) {
    switch (e.type) {
      case SDL_QUIT: running_ = false; break;
      case SDL_WINDOWEVENT:
        if (e.window.event == SDL_WINDOWEVENT_EXPOSED) player.refresh();
        break;
      case SDL_KEYDOWN: {
        if (e.key.repeat) break;  // held keys move once a frame (tick)
        const SDL_Keycode k = e.key.keysym.sym;
        if (k == SDLK_ESCAPE) running_ = false;
        if (k == SDLK_TAB) return true;
        if (k == SDLK_HOME) camera_ = start_, ++moves_, dirty_ = true;
        if (const auto m = move_of(k)) {
          apply(*m);
          held_[k] = now();
        }
        break;
      }
      case SDL_KEYUP: held_.erase(e.key.keysym.sym); break;
      case SDL_MOUSEBUTTONDOWN:
        if (e.button.button == SDL_BUTTON_LEFT) dragging_ = true, drag_x_ = e.button.x, drag_y_ = e.button.y;
        break;
      case SDL_MOUSEMOTION:
        if (dragging_) {
          const int dx = e.motion.x - drag_x_, dy = e.motion.y - drag_y_;
          drag_x_ = e.motion.x, drag_y_ = e.motion.y;
          if (dx || dy) {
            mmplay::turn(camera_, -dx * options_.turn_rate, -dy * options_.turn_rate);
            ++moves_;
            dirty_ = true;
          }
        }
        break;
      case SDL_MOUSEBUTTONUP:
        if (e.button.button == SDL_BUTTON_LEFT) dragging_ = false;
        break;
      default: break;
    }
    return false;
  }

  // Once a frame: keys held longer than a press (0.25 s) move again, then
  // the view of a camera that moved is synthesised and shown.
  bool frame(Stream& stream, Player& player, std::string& error) {
    const double t = now();
    if (t < next_frame_) return true;
    next_frame_ = std::max(next_frame_ + period_, t);
    for (const auto& [key, since] : held_)
      if (t - since > 0.25)
        if (const auto m = move_of(key)) apply(*m);
    if (!dirty_) return true;
    dirty_ = false;
    MmdecPicture pic;
    MmdecViewPlace place{};
    const double t0 = now();
    const int r = mmdec_synthesize_camera(stream.ctx(), &camera_, &pic, &place);
    const double ms = (now() - t0) * 1000.0;
    if (r < 0) {
      if (!have_good_) return error = mmdec_last_error(stream.ctx()), false;
      // Nowhere to be served from (or a motion out of the format's bounds):
      // back to the last camera that was, with the reason in the title.
      camera_ = good_;
      player.set_title("mmplay - walk #" + std::to_string(moves_) + " - blocked: " +
                       mmdec_last_error(stream.ctx()));
      return true;
    }
    char text[256];
    std::snprintf(text, sizeof text,
                  "walk #%u - at (%.3f, %.3f, %.3f) - face %u t %.4f t2 %.4f - distance %.3g - %.2f ms "
                  "(budget %.1f ms%s)",
                  moves_, camera_.cam_to_world[3], camera_.cam_to_world[7], camera_.cam_to_world[11],
                  place.face_id, place.t / 65536.0, place.t2 / 65536.0, place.distance, ms, period_ * 1000.0,
                  ms > period_ * 1000.0 ? ", over budget" : "");
    const bool ok = player.present(pic, text, error);
    mmdec_picture_unref(&pic);
    good_ = camera_;
    have_good_ = true;
    return ok;
  }

 private:
  static double now() { return double(SDL_GetPerformanceCounter()) / double(SDL_GetPerformanceFrequency()); }
  static std::optional<mmplay::Move> move_of(SDL_Keycode k) {
    switch (k) {
      case SDLK_w: case SDLK_UP: return mmplay::Move::forward;
      case SDLK_s: case SDLK_DOWN: return mmplay::Move::back;
      case SDLK_d: case SDLK_RIGHT: return mmplay::Move::right;
      case SDLK_a: case SDLK_LEFT: return mmplay::Move::left;
      case SDLK_e: return mmplay::Move::up;
      case SDLK_q: return mmplay::Move::down;
      default: return std::nullopt;
    }
  }
  void apply(mmplay::Move m) {
    mmplay::move(camera_, m, options_.step);
    ++moves_;
    dirty_ = true;
  }

  const PlayOptions& options_;
  const MmdecCamera start_;
  MmdecCamera camera_, good_{};
  bool have_good_ = false, active_ = false, running_ = true, dirty_ = true, dragging_ = false;
  std::map<SDL_Keycode, double> held_;  // key -> when it went down
  int drag_x_ = 0, drag_y_ = 0;
  unsigned moves_ = 0;
  const double period_;
  double next_frame_ = 0;
};

// Shows, handles the events and advances until quit: the exit status.
int play(const PlayOptions& o, Stream& stream, Player& player, Playback& playback, Walk& walk) {
  std::string error;
  while (playback.running() && walk.running()) {
    if (walk.active()) {
      if (!walk.frame(stream, player, error)) {
        std::fprintf(stderr, "mmplay: %s: %s\n", o.input.c_str(), error.c_str());
        return 1;
      }
      if (!o.screenshot_path.empty()) {
        if (player.screenshot(o.screenshot_path, error)) return 0;
        std::fprintf(stderr, "mmplay: %s\n", error.c_str());
        return 1;
      }
      walk.wait_for_frame();
      SDL_Event e;
      while (SDL_PollEvent(&e))
        if (walk.handle(e, player)) walk.set_active(false);
      continue;
    }
    if (!player.show(playback.view(stream), playback.paused() ? "paused" : "", error)) {
      std::fprintf(stderr, "mmplay: %s: %s\n", o.input.c_str(), error.c_str());
      return 1;
    }
    if (!o.screenshot_path.empty()) {
      if (player.screenshot(o.screenshot_path, error)) return 0;
      std::fprintf(stderr, "mmplay: %s\n", error.c_str());
      return 1;
    }
    playback.wait_for_events();
    SDL_Event e;
    while (SDL_PollEvent(&e)) {
      if (e.type == SDL_KEYDOWN && e.key.keysym.sym == SDLK_TAB && !e.key.repeat) {
        walk.set_active(true);
        break;
      }
      playback.handle(e, player);
    }
    if (!walk.active()) playback.advance();
  }
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  PlayOptions o;
  if (const int status = parse_options(argc, argv, o); status >= 0) return status;
  Stream stream;
  std::optional<View> fixed_view;
  MmdecCamera start{};
  if (const int status = check_start(o, stream, fixed_view, start); status >= 0) return status;

  SDL_SetMainReady();
  Player player(stream, o.input.substr(o.input.find_last_of('/') + 1), o.scale);
  std::string error;
  if (!player.open_window(error)) {
    std::fprintf(stderr, "mmplay: cannot open a window: %s\n", error.c_str());
    return 1;
  }
  Playback playback(o, stream, fixed_view);
  Walk walk(o, start);
  walk.set_active(o.walk);
  return play(o, stream, player, playback, walk);
}
