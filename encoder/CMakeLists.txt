# The encoder library: correspondence (GLM camera maths), quadtree,
# trajectory fit, visible priority (OpenCV). Its rate decisions measure
# PSNR with mm_analysis (analysis/).
add_library(mm_encoder STATIC
  src/arc_candidates.cpp
  src/arc_encoder.cpp
  src/arc_motion.cpp
  src/correspondence.cpp
  src/face_encoder.cpp
  src/frame_residual_encoder.cpp
  src/hole_patch_encoder.cpp
  src/inbetween_synthesis.cpp
  src/keyframe_chain.cpp
  src/keyframe_encoder.cpp
  src/keyframe_planner.cpp
  src/lattice_encoder.cpp
  src/missing_pixels.cpp
  src/node_geometry_encoder.cpp
  src/planar_sequence.cpp
  src/frame_param_coder.cpp
  src/priority.cpp
  src/projective_model.cpp
  src/quadtree.cpp
  src/render_planner.cpp
  src/render_visibility.cpp
  src/sequence_encoder.cpp
  src/sequence_keyframes.cpp
  src/sequence_writer.cpp
  src/trajectory_fit.cpp)
target_include_directories(mm_encoder PUBLIC include PRIVATE src)
find_package(PkgConfig REQUIRED)
pkg_check_modules(AOM REQUIRED IMPORTED_TARGET aom)
target_link_libraries(mm_encoder PUBLIC mm_common mm_bitstream mm_core mm_analysis opencv_core opencv_imgproc
  PRIVATE PkgConfig::AOM)
mm_project_warnings(mm_encoder)

# libmmenc.so: the C API of encoder/include/mmenc/mmenc.h (for Python's
# morphmap.encode and other callers outside C++), linked from the encoder's
# own archives, built position independent for it. Only mmenc_* is exported
# (the version script, written below, hides everything else, and
# --exclude-libs the archives' symbols). Not installed yet.
set_target_properties(mm_encoder PROPERTIES POSITION_INDEPENDENT_CODE ON)  # mm_analysis: analysis/CMakeLists.txt
add_library(mmenc_shared SHARED src/mmenc_api.cpp)
target_include_directories(mmenc_shared PUBLIC include PRIVATE src)
target_link_libraries(mmenc_shared PRIVATE mm_encoder mm_analysis mm_common mm_bitstream mm_core)
target_compile_definitions(mmenc_shared PRIVATE MMENC_BUILDING MMENC_VERSION_STRING="${PROJECT_VERSION}")
set(mmenc_map ${CMAKE_CURRENT_BINARY_DIR}/mmenc.map)
file(WRITE ${mmenc_map} "/* The symbols libmmenc.so exports: encoder/include/mmenc/mmenc.h. */\n{\n  global:\n    mmenc_*;\n  local:\n    *;\n};\n")
set_target_properties(mmenc_shared PROPERTIES OUTPUT_NAME mmenc POSITION_INDEPENDENT_CODE ON
  CXX_VISIBILITY_PRESET hidden VISIBILITY_INLINES_HIDDEN ON VERSION ${PROJECT_VERSION} SOVERSION 0
  LINK_DEPENDS ${mmenc_map})
target_link_options(mmenc_shared PRIVATE "LINKER:--version-script=${mmenc_map}" "LINKER:--exclude-libs,ALL")
if(NOT CMAKE_CXX_FLAGS MATCHES "-fsanitize")
  target_link_options(mmenc_shared PRIVATE "LINKER:--no-undefined")
endif()
mm_project_warnings(mmenc_shared)
