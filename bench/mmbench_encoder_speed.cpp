#include "mmbench_encoder_speed.h"

#include <cstdio>
#include <stdexcept>

#include "mm/encoder/arc_encoder.h"
#include "mm/encoder/keyframe_encoder.h"
#include "mmbench_codec.h"
#include "mmbench_process.h"
#include "mmbench_timing.h"

namespace mm::bench {

void EncoderSpeed::add(const testing::MuseumArc& arc) {
  enc::ArcSettings settings;  // 1 px, as mmenc by default
  settings.motion_model = kMotionModel;
  arc_ms_ += median_ms(reps_, [&] { enc::encode_arc(arc.a(), arc.b(), arc.inbetween(), settings); });
  enc::KeyframeSettings key;  // quality 80, speed 6: mmenc's defaults
  key.lossless = false;
  for (const RgbImage* img : {&arc.frames.front().color, &arc.frames.back().color})
    keyframe_ms_ += median_ms(reps_, [&] { enc::encode_keyframe(*img, key); });
  std::vector<const RgbImage*> frames;
  for (const auto& f : arc.frames) frames.push_back(&f.color);
  write_raw(raw_file(), frames, arcs_ > 0);
  width_ = arc.frames[0].color.width;
  height_ = arc.frames[0].color.height;
  ++arcs_;
  frames_ += int(arc.frames.size());
  inbetweens_ += int(arc.frames.size()) - 2;
  keyframes_ += 2;
}

void EncoderSpeed::report() const {
  if (arcs_ == 0) return;
  std::printf(
      "\nEncoder speed at %dx%d: %d arcs, %d frames (%d in-betweens, %d keyframes); ours on one thread\n",
      width_, height_, arcs_, frames_, inbetweens_, keyframes_);
  std::printf("  morph maps (encode_arc, 1 px, auto model):  %7.2f fps of in-betweens (%.0f ms per arc)\n",
              1000.0 * inbetweens_ / arc_ms_, arc_ms_ / arcs_);
  std::printf("  keyframes (AV1 intra, quality 80, speed 6): %7.2f fps (%.0f ms per keyframe)\n",
              1000.0 * keyframes_ / keyframe_ms_, keyframe_ms_ / keyframes_);
  // A stream of such arcs codes one new keyframe per arc: spacing frames
  // for one arc and one keyframe.
  const double spacing = double(inbetweens_) / arcs_ + 1;
  std::printf("  both, one keyframe per arc of %.0f frames:  %7.2f fps\n", spacing,
              1000.0 * spacing / (arc_ms_ / arcs_ + keyframe_ms_ / keyframes_));
  const std::string input = "ffmpeg -hide_banner -v error -nostdin -f rawvideo -pix_fmt rgb24 -s " +
                            std::to_string(width_) + "x" + std::to_string(height_) + " -r 30 -i " +
                            quoted(raw_file()) +
                            " -c:v libx265 -preset medium -pix_fmt yuv420p -x265-params ";
  for (const auto& [what, params] :
       {std::pair{"x265 -preset medium, yuv420p, default threads", "log-level=error"},
        std::pair{"x265 -preset medium, yuv420p, one thread", "log-level=error:pools=1:frame-threads=1"}}) {
    const std::string cmd = input + params + " -f hevc -y /dev/null";
    bool ok = true;
    const double ms = median_ms(reps_, [&] { ok = ok && run_command(cmd) == 0; });
    if (ok)
      std::printf("  %-44s %7.2f fps (%d frames in %.0f ms, ffmpeg process wall time)\n", what,
                  1000.0 * frames_ / ms, frames_, ms);
    else
      std::printf("  %-44s failed: %s\n", what, cmd.c_str());
  }
}

}  // namespace mm::bench
