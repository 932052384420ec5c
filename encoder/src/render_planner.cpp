// plan_renders (render_planner.h): keyframes to render in full, chosen from
// cameras and depth alone so that the in-betweens' unseen pixels plus the
// keyframes are the fewest pixels per frame.
#include "mm/encoder/render_planner.h"

#include <algorithm>
#include <map>
#include <numeric>
#include <stdexcept>
#include <string>
#include <utility>

namespace mm::enc {
namespace {

bool same_camera(const Camera& a, const Camera& b) {
  return a.cam_to_world == b.cam_to_world && a.k.fx == b.k.fx && a.k.fy == b.k.fy && a.k.cx == b.k.cx &&
         a.k.cy == b.k.cy;
}

// Depth images of the frames the search is looking at, each read once; those
// before the current keyframe are dropped, so at most the frames of one
// keyframe's candidate arcs are held.
class DepthCache {
 public:
  DepthCache(const std::function<DepthImage(std::size_t)>& load, int width, int height)
      : load_(load), width_(width), height_(height) {}

  const DepthImage& get(std::size_t i) {
    auto it = images_.find(i);
    if (it != images_.end()) return it->second;
    DepthImage d = load_(i);
    if (d.width != width_ || d.height != height_ ||
        d.values.size() != std::size_t(d.width) * std::size_t(d.height))
      throw std::invalid_argument("plan_renders: frame " + std::to_string(i) + "'s depth is " +
                                  std::to_string(d.width) + "x" + std::to_string(d.height) + ", expected " +
                                  std::to_string(width_) + "x" + std::to_string(height_));
    return images_.emplace(i, std::move(d)).first->second;
  }
  void forget_before(std::size_t k) { images_.erase(images_.begin(), images_.lower_bound(k)); }

 private:
  const std::function<DepthImage(std::size_t)>& load_;
  int width_, height_;
  std::map<std::size_t, DepthImage> images_;
};

// An arc from keyframe k to candidate keyframe `end`.
struct Arc {
  std::vector<std::size_t> unseen;  // frames k + 1 .. end - 1
  double cost = 0;                  // pixels rendered per frame covered
};

class Planner {
 public:
  Planner(std::size_t frame_count, int width, int height, const std::function<Camera(std::size_t)>& camera,
          const std::function<DepthImage(std::size_t)>& depth, const RenderPlanSettings& settings)
      : last_(frame_count - 1),
        pixels_(std::size_t(width) * std::size_t(height)),
        width_(width),
        height_(height),
        camera_(camera),
        depth_(depth, width, height),
        settings_(settings) {}

  RenderPlan run(const std::function<void(std::size_t, std::size_t)>& progress);

 private:
  std::size_t still_until(std::size_t k) const;
  std::size_t unseen_of(std::size_t f, std::size_t k, std::size_t b);
  Arc evaluate(std::size_t k, std::size_t b);
  std::pair<std::size_t, Arc> next_keyframe(std::size_t k);

  std::size_t last_, pixels_;
  int width_, height_;
  const std::function<Camera(std::size_t)>& camera_;
  DepthCache depth_;
  const RenderPlanSettings& settings_;
  std::size_t passes_ = 0;
};

// The last frame of the run from k on whose cameras all equal k's.
std::size_t Planner::still_until(std::size_t k) const {
  const Camera c = camera_(k);
  std::size_t f = k;
  while (f < last_ && same_camera(camera_(f + 1), c)) ++f;
  return f;
}

// Frame f's unseen pixels with keyframes k and b as sources. A frame showing
// a keyframe's very view has none (and costs no pass).
std::size_t Planner::unseen_of(std::size_t f, std::size_t k, std::size_t b) {
  const Camera target = camera_(f), ck = camera_(k), cb = camera_(b);
  if (same_camera(target, ck) || same_camera(target, cb)) return 0;
  const std::vector<DepthView> sources = {{&depth_.get(k), ck}, {&depth_.get(b), cb}};
  std::vector<std::uint8_t> unseen;
  unseen_pixels(&depth_.get(f), target, width_, height_, sources, settings_.visibility, unseen);
  ++passes_;
  return std::size_t(std::count(unseen.begin(), unseen.end(), std::uint8_t(1)));
}

Arc Planner::evaluate(std::size_t k, std::size_t b) {
  Arc arc;
  for (std::size_t f = k + 1; f < b; ++f) arc.unseen.push_back(unseen_of(f, k, b));
  const std::size_t total = std::accumulate(arc.unseen.begin(), arc.unseen.end(), pixels_);
  arc.cost = double(total) / double(b - k);
  return arc;
}

// The next keyframe after k and its arc. Candidates lie after k's still run,
// at most max_keyint frames beyond it. Lengths 1, 2, 4, ... are tried while
// the cost per frame falls; the best and the tried lengths either side of it
// then bracket the minimum, and the bracket is halved on one side per arc
// tried (the cost per frame falls while an arc's new frames see most of the
// scene and rises once their unseen pixels outgrow the keyframe they save).
std::pair<std::size_t, Arc> Planner::next_keyframe(std::size_t k) {
  const std::size_t start = still_until(k);
  if (start == last_) return {last_, evaluate(k, last_)};  // still to the end: all copies of k
  const std::size_t limit = std::min(last_, start + std::size_t(settings_.max_keyint));
  std::map<std::size_t, Arc> tried;
  const auto cost = [&](std::size_t b) {
    auto it = tried.find(b);
    if (it == tried.end()) it = tried.emplace(b, evaluate(k, b)).first;
    return it->second.cost;
  };
  std::size_t lo = start + 1, best = lo, hi = limit;
  cost(best);  // even when it is the only candidate (the next frame is the last)
  for (std::size_t step = 2; best < limit; step *= 2) {
    const std::size_t b = std::min(limit, start + step);
    if (cost(b) >= cost(best)) {
      hi = b;
      break;
    }
    lo = best;
    best = b;
  }
  while (best - lo > 1 || hi - best > 1) {
    const bool left = best - lo > 1;
    const std::size_t m = left ? lo + (best - lo) / 2 : best + (hi - best) / 2;
    if (cost(m) < cost(best)) {
      (left ? hi : lo) = best;
      best = m;
    } else {
      (left ? lo : hi) = m;
    }
  }
  // The last frame is a keyframe whatever it costs: where the best arc
  // would leave a remainder no longer than itself, reaching the last frame
  // at once can render fewer pixels in all than that arc and a short one.
  if (best < last_ && last_ <= limit && last_ - best <= best - k) {
    const double two_arcs = cost(best) * double(best - k) + evaluate(best, last_).cost * double(last_ - best);
    if (cost(last_) * double(last_ - k) <= two_arcs) best = last_;
  }
  return {best, std::move(tried.at(best))};
}

RenderPlan Planner::run(const std::function<void(std::size_t, std::size_t)>& progress) {
  RenderPlan plan;
  plan.unseen.assign(last_ + 1, 0);
  plan.keyframes.push_back(0);
  std::size_t k = 0;
  while (k < last_) {
    auto [b, arc] = next_keyframe(k);
    // The same view for the next frames: keyframe b moves to the last of
    // them; those frames, and b, then copy it (0 unseen), a longer arc.
    const std::size_t end = still_until(b);
    std::copy(arc.unseen.begin(), arc.unseen.end(), plan.unseen.begin() + std::ptrdiff_t(k + 1));
    plan.keyframes.push_back(end);
    k = end;
    depth_.forget_before(k);
    if (progress) progress(k, last_);
  }
  plan.pixels_to_render = plan.keyframes.size() * pixels_ +
                          std::accumulate(plan.unseen.begin(), plan.unseen.end(), std::size_t(0));
  plan.visibility_passes = passes_;
  return plan;
}

void check_settings(std::size_t frame_count, int width, int height,
                    const std::function<Camera(std::size_t)>& camera,
                    const std::function<DepthImage(std::size_t)>& depth, const RenderPlanSettings& s) {
  const auto fail = [](const std::string& what) { throw std::invalid_argument("plan_renders: " + what); };
  if (!depth)
    fail(
        "every frame's depth is needed (a depth-only render pass): from cameras alone the planner cannot "
        "tell what the in-betweens miss, and fixed keyframe spacing cannot be improved on");
  if (!camera) fail("no cameras");
  if (frame_count == 0) fail("no frames");
  if (width < 1 || height < 1) fail("the frame size must be positive");
  if (s.max_keyint < 1) fail("max_keyint must be at least 1");
  if (s.visibility.sample_step < 1) fail("sample_step must be at least 1");
  if (!(s.visibility.depth_tolerance >= 0)) fail("depth_tolerance must not be negative");
}

}  // namespace

RenderPlan plan_renders(std::size_t frame_count, int width, int height,
                        const std::function<Camera(std::size_t)>& camera,
                        const std::function<DepthImage(std::size_t)>& depth,
                        const RenderPlanSettings& settings,
                        const std::function<void(std::size_t, std::size_t)>& progress) {
  check_settings(frame_count, width, height, camera, depth, settings);
  return Planner(frame_count, width, height, camera, depth, settings).run(progress);
}

}  // namespace mm::enc
