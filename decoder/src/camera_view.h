// The view of a camera the caller gives (mmdec_synthesize_camera): which
// face and barycentric weights serve it, and each source's projective params
// for it, from the nodes' cameras that the NODE chunks carry. Informative and
// in floating point, like mmdec_motion_extent: it chooses the parameters of
// a view, which is then decoded exactly as any view (spec.md 5) is.
#pragma once

#include <array>
#include <cstdint>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "mm/bitstream/stream.h"

namespace mm::dec {

// A pinhole camera in spec.md 2.2's conventions: pixels, and the 3x4
// camera-to-world matrix (row-major, OpenGL axes: the camera looks down -z).
struct ViewCamera {
  double fx = 0, fy = 0, cx = 0, cy = 0;
  std::array<double, 12> cam_to_world{};
};

// What a face offers the placement: its nodes' cameras, its motion model and,
// for models with params, its endpoints (from which the disparity unit of
// its params is read back).
struct FaceCameras {
  std::uint32_t face_id = 0;
  int source_count = 2;
  std::uint8_t motion_model = 0;
  std::array<std::uint32_t, 3> node_ids{};
  std::array<ViewCamera, 3> nodes;
  bs::FaceParamState endpoints;  // usable for motion_model 1 and 2
};

struct CameraPlacement {
  std::uint32_t face_id = 0;
  std::uint32_t t = 0, t2 = 0;               // barycentric weights of sources 1 and 2, in 1/65536
  std::vector<bs::ProjectiveParams> params;  // per source; empty for motion_model 0
  double distance = 0;                       // from the camera's centre to the face's nearest point
};

// False with a message when the camera is not a pinhole camera with a rigid
// pose (finite, positive focal lengths, a rotation).
bool valid_camera(const ViewCamera& camera, std::string& error);
// The same camera to within the rounding of a stored double (1e-9
// relative): a coded node's own camera.
bool same_camera(const ViewCamera& a, const ViewCamera& b);

// The face whose nodes' centres come nearest the camera's centre (an arc's
// segment, a triangle of a lattice), the weights of that nearest point, and
// the params from each source to the camera. A camera outside every face is
// served from the nearest point of the nearest face (the lattice's border);
// ties go to the lower face_id. Params that do not fit spec.md 3.6.1's
// bounds are an error.
bool place_camera(const ViewCamera& camera, const std::vector<FaceCameras>& faces, CameraPlacement& out,
                  std::string& error);

// The node camera and the face summary as their chunks carry them (the
// block list is not read).
std::optional<ViewCamera> node_camera(const bs::ChunkRef& node);
std::optional<FaceCameras> face_cameras(const bs::ChunkRef& face,
                                        const std::function<std::optional<ViewCamera>(std::uint32_t)>& node);

}  // namespace mm::dec
