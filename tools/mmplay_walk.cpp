#include "mmplay_walk.h"

#include <nlohmann/json.hpp>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <numbers>

namespace mmplay {
namespace {

using nlohmann::json;

double deg(double d) { return d * std::numbers::pi / 180.0; }

// 3x3 rotation part, row-major: r[row][col] = cam_to_world[4 * row + col].
double& at(MmdecCamera& c, int row, int col) { return c.cam_to_world[4 * row + col]; }

}  // namespace

bool read_start_camera(const std::string& path, unsigned width, unsigned height, MmdecCamera& out,
                       std::string& error) {
  json root;
  try {
    std::ifstream in(path);
    if (!in) return error = path + ": cannot open", false;
    root = json::parse(in);
    if (!root.is_object()) return error = path + ": the top level is not a JSON object", false;
    if (!root.contains("frames") || !root["frames"].is_array() || root["frames"].empty())
      return error = path + ": no \"frames\"", false;
    const json& frame = root["frames"][0];
    if (!frame.is_object()) return error = path + ": frames[0] is not an object", false;
    const auto has = [&](const char* k) { return frame.contains(k) || root.contains(k); };
    const auto number = [&](const char* k) {
      const json& v = frame.contains(k) ? frame.at(k) : root.at(k);
      if (!v.is_number()) throw std::runtime_error(std::string("field \"") + k + "\" is not a number");
      const double d = v.get<double>();
      if (!std::isfinite(d)) throw std::runtime_error(std::string("field \"") + k + "\" is not finite");
      return d;
    };
    if (!has("w") || !has("h")) return error = path + ": missing \"w\" or \"h\" (the image size)", false;
    const double w = number("w"), h = number("h");
    if (w != double(width) || h != double(height)) {
      error = path + ": the cameras are for " + std::to_string(long(w)) + "x" + std::to_string(long(h)) +
              " images, the stream is " + std::to_string(width) + "x" + std::to_string(height);
      return false;
    }
    MmdecCamera c{};
    if (!has("fl_x") && has("camera_angle_x")) {
      c.fx = 0.5 * w / std::tan(0.5 * number("camera_angle_x"));
      c.fy = has("camera_angle_y") ? 0.5 * h / std::tan(0.5 * number("camera_angle_y")) : c.fx;
    } else {
      if (!has("fl_x")) return error = path + ": missing \"fl_x\"", false;
      c.fx = number("fl_x");
      c.fy = has("fl_y") ? number("fl_y") : c.fx;
    }
    c.cx = has("cx") ? number("cx") : 0.5 * w;
    c.cy = has("cy") ? number("cy") : 0.5 * h;
    if (!frame.contains("transform_matrix")) return error = path + ": frames[0] has no transform_matrix", false;
    const json& m = frame.at("transform_matrix");
    if (!m.is_array() || m.size() != 4) return error = path + ": transform_matrix is not 4x4", false;
    for (int r = 0; r < 3; ++r) {
      if (!m[r].is_array() || m[r].size() != 4) return error = path + ": transform_matrix is not 4x4", false;
      for (int col = 0; col < 4; ++col) {
        if (!m[r][col].is_number()) return error = path + ": transform_matrix holds a non-number", false;
        c.cam_to_world[4 * r + col] = m[r][col].get<double>();
      }
    }
    out = c;
    return true;
  } catch (const std::exception& e) {
    error = path + ": " + e.what();
    return false;
  }
}

MmdecCamera default_camera(unsigned width, unsigned height) {
  MmdecCamera c{};
  c.fx = c.fy = double(width);
  c.cx = 0.5 * width;
  c.cy = 0.5 * height;
  c.cam_to_world[0] = c.cam_to_world[5] = c.cam_to_world[10] = 1.0;
  return c;
}

void move(MmdecCamera& c, Move m, double step) {
  double axis[3] = {0.0, 0.0, 0.0};
  for (int i = 0; i < 3; ++i) {
    switch (m) {
      case Move::forward: axis[i] = -at(c, i, 2); break;
      case Move::back: axis[i] = at(c, i, 2); break;
      case Move::right: axis[i] = at(c, i, 0); break;
      case Move::left: axis[i] = -at(c, i, 0); break;
      case Move::up: axis[i] = i == 1 ? 1.0 : 0.0; break;
      case Move::down: axis[i] = i == 1 ? -1.0 : 0.0; break;
    }
  }
  for (int i = 0; i < 3; ++i) at(c, i, 3) = at(c, i, 3) + step * axis[i];
}

void turn(MmdecCamera& c, double yaw_deg, double pitch_deg, double max_pitch_deg) {
  double r[3][3];
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) r[i][j] = at(c, i, j);
  // Pitch first, about the camera's x axis: R * Rx(p), limited by the
  // elevation of the view direction (-z).
  const double elevation = std::asin(std::clamp(-r[1][2], -1.0, 1.0)) * 180.0 / std::numbers::pi;
  const double p = deg(std::clamp(elevation + pitch_deg, -max_pitch_deg, max_pitch_deg) - elevation);
  const double cp = std::cos(p), sp = std::sin(p);
  for (int i = 0; i < 3; ++i) {
    const double y = r[i][1], z = r[i][2];
    r[i][1] = cp * y + sp * z;
    r[i][2] = -sp * y + cp * z;
  }
  // Then yaw about world +Y: Ry(a) * R.
  const double a = deg(yaw_deg), ca = std::cos(a), sa = std::sin(a);
  for (int j = 0; j < 3; ++j) {
    const double x = r[0][j], z = r[2][j];
    r[0][j] = ca * x + sa * z;
    r[2][j] = -sa * x + ca * z;
  }
  // Gram-Schmidt on the columns (x, then y, z = x cross y).
  const auto normalize = [&](int j) {
    const double n = std::sqrt(r[0][j] * r[0][j] + r[1][j] * r[1][j] + r[2][j] * r[2][j]);
    for (int i = 0; i < 3; ++i) r[i][j] /= n;
  };
  normalize(0);
  const double d = r[0][0] * r[0][1] + r[1][0] * r[1][1] + r[2][0] * r[2][1];
  for (int i = 0; i < 3; ++i) r[i][1] -= d * r[i][0];
  normalize(1);
  r[0][2] = r[1][0] * r[2][1] - r[2][0] * r[1][1];
  r[1][2] = r[2][0] * r[0][1] - r[0][0] * r[2][1];
  r[2][2] = r[0][0] * r[1][1] - r[1][0] * r[0][1];
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) at(c, i, j) = r[i][j];
}

}  // namespace mmplay
