// Small helpers shared by the command-line programs.
#pragma once

#include <cstdint>
#include <cstdio>
#include <optional>
#include <string>
#include <utility>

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

// Parses a frame range "A:B" (inclusive), "A:", ":B" or "N" against `count`
// frames; nullopt unless 0 <= A <= B < count and both are plain decimals.
inline std::optional<std::pair<std::uint32_t, std::uint32_t>> parse_range(const std::string& text,
                                                                          std::uint32_t count) {
  if (count == 0) return std::nullopt;
  auto number = [](const std::string& part, std::uint32_t& v) {
    if (part.empty() || part.size() > 9 || part.find_first_not_of("0123456789") != std::string::npos)
      return false;
    v = std::uint32_t(std::stoul(part));
    return true;
  };
  std::uint32_t a = 0, b = count - 1;
  const auto colon = text.find(':');
  if (colon == std::string::npos) {
    if (!number(text, a)) return std::nullopt;
    b = a;
  } else {
    if (colon > 0 && !number(text.substr(0, colon), a)) return std::nullopt;
    if (colon + 1 < text.size() && !number(text.substr(colon + 1), b)) return std::nullopt;
  }
  if (a > b || b >= count) return std::nullopt;
  return std::pair{a, b};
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
