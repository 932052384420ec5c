# The encoder library: correspondence (GLM camera maths), quadtree,
# trajectory fit, visible priority (OpenCV). Its rate decisions measure
# PSNR with mm_analysis (analysis/).
add_library(mm_encoder STATIC
  src/arc_candidates.cpp
  src/arc_encoder.cpp
  src/arc_motion.cpp
  src/correspondence.cpp
  src/face_encoder.cpp
  src/hole_patch_encoder.cpp
  src/keyframe_encoder.cpp
  src/keyframe_planner.cpp
  src/lattice_encoder.cpp
  src/node_geometry_encoder.cpp
  src/planar_sequence.cpp
  src/frame_param_coder.cpp
  src/priority.cpp
  src/projective_model.cpp
  src/quadtree.cpp
  src/sequence_encoder.cpp
  src/trajectory_fit.cpp)
target_include_directories(mm_encoder PUBLIC include PRIVATE src)
find_package(PkgConfig REQUIRED)
pkg_check_modules(AOM REQUIRED IMPORTED_TARGET aom)
target_link_libraries(mm_encoder PUBLIC mm_common mm_bitstream mm_core mm_analysis opencv_core opencv_imgproc
  PRIVATE PkgConfig::AOM)
mm_project_warnings(mm_encoder)
