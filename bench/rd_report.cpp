#include "rd_report.h"

#include <cmath>
#include <fstream>
#include <stdexcept>

namespace rd {
namespace {

// "%.*f" of v, or "-" when it was not measured (NaN).
std::string fixed(double v, int decimals) {
  if (std::isnan(v)) return "-";
  char text[48];
  std::snprintf(text, sizeof text, "%.*f", decimals, v);
  return text;
}

std::string bd_cell(const BdRate& bd) {
  if (!bd.ok()) return bd.failure;
  char text[80];
  std::snprintf(text, sizeof text, "%+.1f%% [%.2f, %.2f]", bd.percent, bd.psnr_lo, bd.psnr_hi);
  return text;
}

// CSV field: quoted when it holds a comma or a quote.
std::string field(const std::string& s) {
  if (s.find_first_of(",\"") == std::string::npos) return s;
  std::string out = "\"";
  for (const char c : s) out += c == '"' ? std::string("\"\"") : std::string(1, c);
  return out + "\"";
}

std::string csv_number(double v, int decimals) {
  return std::isnan(v) ? "" : fixed(v, decimals);
}

}  // namespace

void print_path_table(std::FILE* out, const PathResult& r) {
  std::fprintf(
      out,
      "\n== %s: %dx%d (supersample %d), %d frames at %g fps; peers fed %s (that round trip alone, no coding: "
      "%s dB)\n",
      r.path.c_str(), r.width, r.height, r.supersample, r.frames, r.fps, r.pix_fmt.c_str(),
      fixed(r.format_ceiling_psnr, 2).c_str());
  std::fprintf(out, "%-5s %-9s %9s %8s %8s %9s %8s %7s  %s\n", "codec", "setting", "kbit/s", "bpp", "PSNR",
               "ffmpeg", "mmdec", "enc s", "note");
  for (const RdPoint& p : r.points)
    std::fprintf(out, "%-5s %-9s %9s %8s %8s %9s %8s %7s  %s\n", p.codec.c_str(), p.setting.c_str(),
                 fixed(p.kbps, 1).c_str(), fixed(p.bpp, 4).c_str(), fixed(p.psnr, 2).c_str(),
                 fixed(p.psnr_ffmpeg, 2).c_str(), fixed(p.psnr_mmdec, 2).c_str(),
                 fixed(p.encode_seconds, 1).c_str(), p.note.c_str());
  std::fflush(out);
}

void print_bd_table(std::FILE* out, const std::vector<PathResult>& results,
                    const std::vector<std::string>& peers) {
  std::fprintf(
      out,
      "\n== BD-rate of ours against each peer (VCEG-M33, log-rate cubic in RGB PSNR; negative = ours "
      "needs less rate), [overlapping PSNR interval, dB]\n");
  std::fprintf(out, "%-7s", "path");
  for (const std::string& peer : peers) std::fprintf(out, " %-24s", peer.c_str());
  std::fprintf(out, "\n");
  for (const PathResult& r : results) {
    std::fprintf(out, "%-7s", r.path.c_str());
    for (const std::string& peer : peers) {
      std::string cell = "-";
      for (const auto& [name, bd] : r.bd)
        if (name == peer) cell = bd_cell(bd);
      std::fprintf(out, " %-24s", cell.c_str());
    }
    std::fprintf(out, "\n");
  }
  std::fflush(out);
}

void write_csv(const std::filesystem::path& file, const std::vector<PathResult>& results) {
  std::ofstream out(file);
  if (!out) throw std::runtime_error(file.string() + ": cannot write");
  out << "record,path,width,height,supersample,frames,fps,pix_fmt,codec,setting,bytes,kbps,bpp,psnr_db,psnr_"
         "ffmpeg_db,"
         "psnr_mmdec_db,encode_s,note,bd_rate_pct,overlap_lo_db,overlap_hi_db,bd_failure\n";
  for (const PathResult& r : results) {
    const std::string common = field(r.path) + "," + std::to_string(r.width) + "," +
                               std::to_string(r.height) + "," + std::to_string(r.supersample) + "," +
                               std::to_string(r.frames) + "," + fixed(r.fps, 3) + "," + r.pix_fmt + ",";
    out << "ceiling," << common << r.pix_fmt << ",round trip,,,," << csv_number(r.format_ceiling_psnr, 4)
        << ",,,,,,,,\n";
    for (const RdPoint& p : r.points)
      out << "point," << common << field(p.codec) << "," << field(p.setting) << "," << p.bytes << ","
          << csv_number(p.kbps, 3) << "," << csv_number(p.bpp, 6) << "," << csv_number(p.psnr, 4) << ","
          << csv_number(p.psnr_ffmpeg, 4) << "," << csv_number(p.psnr_mmdec, 4) << ","
          << csv_number(p.encode_seconds, 3) << "," << field(p.note) << ",,,,\n";
    for (const auto& [peer, bd] : r.bd)
      out << "bdrate," << common << "ours vs " << field(peer) << ",,,,,,,,,,"
          << (bd.ok() ? fixed(bd.percent, 3) : "") << "," << (bd.ok() ? fixed(bd.psnr_lo, 4) : "") << ","
          << (bd.ok() ? fixed(bd.psnr_hi, 4) : "") << "," << field(bd.failure) << "\n";
  }
  if (!out) throw std::runtime_error(file.string() + ": write failed");
}

}  // namespace rd
