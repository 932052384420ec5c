// mmplay's walkthrough camera: where it starts (a transforms.json's frame 0,
// or a default) and how keys and drags move it. Plain arithmetic on the
// public API's MmdecCamera, kept apart from SDL so that a test can repeat it.
#pragma once

#include <mmdec/mmdec.h>

#include <string>

namespace mmplay {

// Frame 0's camera of a transforms.json-style file (fl_x / fl_y or
// camera_angle_x / camera_angle_y, cx, cy, w, h, frames[0].transform_matrix;
// a frame's own fields override the file's). False with `error` set when the
// file cannot be read, lacks a field, or is for another image size than
// width x height.
bool read_start_camera(const std::string& path, unsigned width, unsigned height, MmdecCamera& out,
                       std::string& error);

// Without a camera file: fx = fy = width, cx = width / 2, cy = height / 2,
// the identity pose (at the origin, looking down -z).
MmdecCamera default_camera(unsigned width, unsigned height);

// Moves the camera's centre by `step` along a unit direction: one of the
// camera's axes (OpenGL axes: x right, y up, z backwards) or world +Y.
// centre[i] = centre[i] + step * axis[i], in that order (tests repeat it).
enum class Move { forward, back, right, left, up, down };
void move(MmdecCamera& c, Move m, double step);

// Turns the camera: yaw about world +Y by `yaw_deg`, then pitch about the
// camera's own x axis by `pitch_deg`, the pitch limited so that the view
// direction stays within `max_pitch_deg` of the horizontal. The rotation is
// re-orthonormalised afterwards so that it stays rigid.
void turn(MmdecCamera& c, double yaw_deg, double pitch_deg, double max_pitch_deg = 85.0);

}  // namespace mmplay
