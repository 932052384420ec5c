// Frame lists on the command line: "0,8,16" or "0-4,9" (ranges inclusive),
// as mmscene --only-frames and mmenc --keyframes take them.
#pragma once

#include <algorithm>
#include <optional>
#include <string>
#include <vector>

namespace mm::cli {

// Sorted unique indices in [0, frame_count); nullopt and `error` (naming no
// option) if the text is not such a list.
inline std::optional<std::vector<int>> parse_frame_list(const std::string& text, int frame_count,
                                                        std::string& error) {
  const auto number = [&](const std::string& t, int& v) {
    if (t.empty() || t.size() > 9 || t.find_first_not_of("0123456789") != std::string::npos) {
      error = "'" + t + "' is not a frame index";
      return false;
    }
    v = std::stoi(t);
    if (v >= frame_count) {
      error = "frame " + t + " is not in [0, " + std::to_string(frame_count - 1) + "]";
      return false;
    }
    return true;
  };
  if (text.empty()) {
    error = "the list is empty";
    return std::nullopt;
  }
  std::vector<int> out;
  for (std::size_t pos = 0; pos <= text.size();) {
    const std::size_t comma = std::min(text.find(',', pos), text.size());
    const std::string item = text.substr(pos, comma - pos);
    const std::size_t dash = item.find('-');
    int a = 0, b = 0;
    if (dash == std::string::npos) {
      if (!number(item, a)) return std::nullopt;
      b = a;
    } else {
      if (!number(item.substr(0, dash), a) || !number(item.substr(dash + 1), b)) return std::nullopt;
      if (b < a) {
        error = "range '" + item + "' runs backwards";
        return std::nullopt;
      }
    }
    for (int v = a; v <= b; ++v) out.push_back(v);
    pos = comma + 1;
  }
  std::sort(out.begin(), out.end());
  out.erase(std::unique(out.begin(), out.end()), out.end());
  return out;
}

}  // namespace mm::cli
