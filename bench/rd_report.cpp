// What mm_rd_bench prints and writes: a table per path, the BD-rate summary
// and a CSV of everything, which plot.py draws.
#include <algorithm>
#include <cstdio>

#include "rd_bench.h"

namespace mm::bench {
namespace {

std::string bd_cell(const BdRate& bd) {
  if (!bd.ok()) return bd.failure;
  char text[80];
  std::snprintf(text, sizeof text, "%+.1f%% [%.2f, %.2f]", bd.percent, bd.psnr_lo, bd.psnr_hi);
  return text;
}

}  // namespace

std::vector<RatePoint> PathResult::curve(const std::string& codec) const {
  std::vector<RatePoint> out;
  for (const RdPoint& p : points)
    if (p.codec == codec) out.push_back({p.kbps, p.psnr});
  return out;
}

void print_path_table(const PathResult& r) {
  const Scene& s = r.scene;
  const std::string origin =
      s.source.empty() ? "supersample " + std::to_string(s.supersample) : "rendered in " + s.source;
  std::printf(
      "\n== %s: %dx%d (%s), %d frames at %g fps; peers fed %s (that round trip alone, no coding: "
      "%s dB)\n",
      s.path.c_str(), s.width, s.height, origin.c_str(), s.frames, s.fps, r.pix_fmt.c_str(),
      fixed(r.format_ceiling_psnr, 2).c_str());
  std::printf("%-5s %-9s %9s %8s %8s %9s %8s %7s  %s\n", "codec", "setting", "kbit/s", "bpp", "PSNR",
              "ffmpeg", "mmdec", "enc s", "note");
  for (const RdPoint& p : r.points)
    std::printf("%-5s %-9s %9s %8s %8s %9s %8s %7s  %s\n", p.codec.c_str(), p.setting.c_str(),
                fixed(p.kbps, 1).c_str(), fixed(p.bpp, 4).c_str(), fixed(p.psnr, 2).c_str(),
                fixed(p.psnr_ffmpeg, 2).c_str(), fixed(p.psnr_mmdec, 2).c_str(),
                fixed(p.encode_seconds, 1).c_str(), p.note.c_str());
  std::fflush(stdout);
}

void print_bd_table(const std::vector<PathResult>& results, const std::vector<std::string>& peers) {
  std::printf(
      "\n== BD-rate of ours against each peer (VCEG-M33, log-rate cubic in RGB PSNR; negative = ours "
      "needs less rate), [overlapping PSNR interval, dB]; peers fed %s\n",
      results.empty() ? "-" : results.front().pix_fmt.c_str());
  int width = 7;
  for (const PathResult& r : results) width = std::max(width, int(r.scene.path.size()));
  std::printf("%-*s", width, "path");
  for (const std::string& peer : peers) std::printf(" %-24s", peer.c_str());
  std::printf("\n");
  for (const PathResult& r : results) {
    std::printf("%-*s", width, r.scene.path.c_str());
    for (const std::string& peer : peers) {
      std::string cell = "-";
      for (const auto& [name, bd] : r.bd)
        if (name == peer) cell = bd_cell(bd);
      std::printf(" %-24s", cell.c_str());
    }
    std::printf("\n");
  }
  std::fflush(stdout);
}

void write_rd_csv(const std::string& file, const std::vector<PathResult>& results) {
  std::vector<std::vector<std::string>> rows = {
      {"record",      "path",          "width",          "height",        "supersample", "frames",
       "fps",         "pix_fmt",       "codec",          "setting",       "bytes",       "kbps",
       "bpp",         "psnr_db",       "psnr_ffmpeg_db", "psnr_mmdec_db", "encode_s",    "note",
       "bd_rate_pct", "overlap_lo_db", "overlap_hi_db",  "bd_failure",    "source"}};
  for (const PathResult& r : results) {
    const Scene& s = r.scene;
    const std::vector<std::string> common = {s.path,
                                             std::to_string(s.width),
                                             std::to_string(s.height),
                                             s.source.empty() ? std::to_string(s.supersample) : "",
                                             std::to_string(s.frames),
                                             fixed(s.fps, 3),
                                             r.pix_fmt};
    auto add = [&](std::vector<std::string> fields) {
      fields.insert(fields.begin() + 1, common.begin(), common.end());
      fields.resize(rows[0].size());
      fields.back() = s.source;  // a --scene-dir's directory; empty for an mmscene render
      rows.push_back(fields);
    };
    add({"ceiling", r.pix_fmt, "round trip", "", "", "", fixed(r.format_ceiling_psnr, 4, "")});
    for (const RdPoint& p : r.points)
      add({"point", p.codec, p.setting, std::to_string(p.bytes), fixed(p.kbps, 3, ""), fixed(p.bpp, 6, ""),
           fixed(p.psnr, 4, ""), fixed(p.psnr_ffmpeg, 4, ""), fixed(p.psnr_mmdec, 4, ""),
           fixed(p.encode_seconds, 3, ""), p.note});
    for (const auto& [peer, bd] : r.bd) {
      const double na = kNa;
      add({"bdrate", "ours vs " + peer, "", "", "", "", "", "", "", "", "",
           fixed(bd.ok() ? bd.percent : na, 3, ""), fixed(bd.ok() ? bd.psnr_lo : na, 4, ""),
           fixed(bd.ok() ? bd.psnr_hi : na, 4, ""), bd.failure});
    }
  }
  write_csv(file, rows);
}

}  // namespace mm::bench
