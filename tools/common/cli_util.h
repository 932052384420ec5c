// Small helpers shared by the command-line programs.
#pragma once

#include <cstdio>
#include <optional>
#include <string>

namespace mm::cli {

struct Size2 {
  int a = 0, b = 0;
};

// Parses "WxH" (e.g. "640x360") with both parts in [1, limit].
inline std::optional<Size2> parse_size(const std::string& text, int limit = 65536) {
  const size_t x = text.find('x');
  if (x == std::string::npos || x == 0 || x + 1 >= text.size()) return std::nullopt;
  try {
    size_t used_a = 0, used_b = 0;
    const int a = std::stoi(text.substr(0, x), &used_a);
    const int b = std::stoi(text.substr(x + 1), &used_b);
    if (used_a != x || used_b != text.size() - x - 1) return std::nullopt;
    if (a < 1 || b < 1 || a > limit || b > limit) return std::nullopt;
    return Size2{a, b};
  } catch (const std::exception&) {
    return std::nullopt;
  }
}

// A one-line progress bar on stderr, drawn only when stderr is a terminal.
class Progress {
 public:
  Progress(const char* label, bool enabled) : label_(label), enabled_(enabled) {}
  void update(int done, int total) {
    if (!enabled_ || total <= 0) return;
    const int width = 30, filled = done * width / total;
    std::fprintf(stderr, "\r%s [%.*s%*s] %d/%d", label_, filled, "##############################",
                 width - filled, "", done, total);
    if (done == total) std::fputc('\n', stderr);
    std::fflush(stderr);
  }

 private:
  const char* label_;
  bool enabled_;
};

}  // namespace mm::cli
