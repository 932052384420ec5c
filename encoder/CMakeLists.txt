# The encoder library: correspondence (GLM camera maths), quadtree,
# trajectory fit, visible priority, reference modes and metrics (OpenCV).
add_library(mm_encoder STATIC
  src/arc_encoder.cpp
  src/correspondence.cpp
  src/face_encoder.cpp
  src/hole_patches.cpp
  src/keyframe_encoder.cpp
  src/keyframe_planner.cpp
  src/lattice_encoder.cpp
  src/priority.cpp
  src/projective_model.cpp
  src/quadtree.cpp
  src/reference.cpp
  src/sequence_encoder.cpp
  src/trajectory_fit.cpp)
target_include_directories(mm_encoder PUBLIC include PRIVATE src)
find_package(PkgConfig REQUIRED)
pkg_check_modules(AOM REQUIRED IMPORTED_TARGET aom)
target_link_libraries(mm_encoder PUBLIC mm_common mm_bitstream mm_core opencv_core opencv_imgproc
  PRIVATE PkgConfig::AOM)
mm_project_warnings(mm_encoder)

# Quality metrics on their own, so tools that only measure need not link the
# encoder.
add_library(mm_metrics STATIC src/metrics.cpp)
target_include_directories(mm_metrics PUBLIC include)
target_link_libraries(mm_metrics PUBLIC mm_image opencv_core opencv_imgproc)
mm_project_warnings(mm_metrics)
target_link_libraries(mm_encoder PUBLIC mm_metrics)
