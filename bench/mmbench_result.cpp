#include "mmbench_result.h"

#include <cstdio>
#include <stdexcept>

namespace mm::bench {

void ErrorSum::add(const RgbImage& test, const RgbImage& truth) {
  if (test.pixels.size() != truth.pixels.size()) throw std::invalid_argument("ErrorSum: sizes differ");
  double s = 0;
  for (std::size_t i = 0; i < test.pixels.size(); ++i) {
    const double d = double(test.pixels[i]) - double(truth.pixels[i]);
    s += d * d;
  }
  sse += s;
  samples += double(test.pixels.size());
}

namespace {

bool same_number(double a, double b) {
  return (std::isnan(a) && std::isnan(b)) || a == b;
}

}  // namespace

bool Measurement::same_config(const Measurement& o) const {
  return method == o.method && width == o.width && height == o.height &&
         same_number(threshold, o.threshold) && mode == o.mode && threads == o.threads;
}

std::vector<Measurement> combine_paths(const std::vector<Measurement>& rows) {
  std::vector<Measurement> out;
  std::vector<int> counts;
  for (const Measurement& r : rows) {
    if (r.path == "all") continue;
    std::size_t k = 0;
    while (k < out.size() && !out[k].same_config(r)) ++k;
    if (k == out.size()) {
      Measurement m = r;
      m.path = "all";
      m.decode_ms = m.net_ms = m.encode_ms = m.cpu_ms = 0;
      m.blocks_per_pixel = std::isnan(r.blocks_per_pixel) ? kNa : 0;
      m.error = {};
      m.motion_model = -1;
      m.threads_differ = false;
      out.push_back(m);
      counts.push_back(0);
    }
    Measurement& m = out[k];
    m.decode_ms += r.decode_ms;
    m.cpu_ms += r.cpu_ms;
    m.net_ms += r.net_ms;
    m.encode_ms += r.encode_ms;
    m.blocks_per_pixel += r.blocks_per_pixel;
    m.error.add(r.error);
    m.threads_differ = m.threads_differ || r.threads_differ;
    ++counts[k];
  }
  for (std::size_t k = 0; k < out.size(); ++k) {
    out[k].decode_ms /= counts[k];
    out[k].cpu_ms /= counts[k];
    out[k].net_ms /= counts[k];
    out[k].encode_ms /= counts[k];
    out[k].blocks_per_pixel /= counts[k];
  }
  return out;
}

namespace {

// Empty for a field that does not apply.
std::string field(double v, int decimals = -1) {
  if (std::isnan(v)) return "";
  char buf[64];
  if (decimals < 0)
    std::snprintf(buf, sizeof buf, "%.6g", v);
  else
    std::snprintf(buf, sizeof buf, "%.*f", decimals, v);
  return buf;
}

}  // namespace

void write_csv(const std::string& file, const std::vector<Measurement>& rows) {
  FILE* f = std::fopen(file.c_str(), "w");
  if (!f) throw std::runtime_error("mmbench: cannot write " + file);
  std::fprintf(f, "method,path,size,threshold,mode,threads,blocks_per_pixel,decode_ms,floor_ms,psnr_db\n");
  for (const Measurement& r : rows)
    std::fprintf(f, "%s,%s,%s,%s,%s,%s,%s,%s,%s,%s\n", r.method.c_str(), r.path.c_str(), r.size().c_str(),
                 field(r.threshold).c_str(), r.mode.c_str(),
                 r.threads ? std::to_string(r.threads).c_str() : "", field(r.blocks_per_pixel).c_str(),
                 field(r.decode_ms).c_str(), field(r.floor_ms).c_str(), field(r.psnr_db(), 4).c_str());
  std::fclose(f);
}

}  // namespace mm::bench
