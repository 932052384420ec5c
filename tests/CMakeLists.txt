include(GoogleTest)

# mm_add_test(name sources... LIBS libs...): one GoogleTest binary, each of
# its tests registered with ctest under `labels`.
function(mm_add_test name)
  cmake_parse_arguments(T "" "" "SOURCES;LIBS;LABELS" ${ARGN})
  add_executable(${name} ${T_SOURCES})
  target_link_libraries(${name} PRIVATE ${T_LIBS} GTest::gtest GTest::gtest_main)
  target_compile_definitions(${name} PRIVATE MM_TEST_TMPDIR="${CMAKE_CURRENT_BINARY_DIR}/tmp")
  # Shared fixtures (scenes rendered in memory, error measures).
  target_include_directories(${name} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/support)
  mm_project_warnings(${name})
  if(NOT T_LABELS)
    set(T_LABELS unit)
  endif()
  gtest_discover_tests(${name} PROPERTIES LABELS "${T_LABELS}" DISCOVERY_TIMEOUT 60)
endfunction()

mm_add_test(camera_test SOURCES camera_test.cpp LIBS mm_common)
mm_add_test(scene_reprojection_test SOURCES scene_reprojection_test.cpp
  LIBS mm_scene_writer mm_input)
mm_add_test(input_reader_test SOURCES input_reader_test.cpp
  LIBS mm_input mm_imageio nlohmann_json::nlohmann_json)
mm_add_test(metrics_test SOURCES metrics_test.cpp LIBS mm_analysis)
mm_add_test(core_scene_test SOURCES core_scene_test.cpp LIBS mm_encoder mm_analysis_reference mm_decoder mm_scene)
mm_add_test(decoder_core_test SOURCES decoder_core_test.cpp LIBS mm_core)
mm_add_test(planar_block_test SOURCES planar_block_test.cpp LIBS mm_core)
mm_add_test(bitstream_test SOURCES bitstream_test.cpp LIBS mm_bitstream mm_encoder mm_scene)
mm_add_test(frame_params_test SOURCES frame_params_test.cpp LIBS mm_bitstream)
mm_add_test(camera_view_test SOURCES camera_view_test.cpp LIBS mm_encoder mm_decoder mm_scene mm_analysis)
mm_add_test(arith_coder_test SOURCES arith_coder_test.cpp LIBS mm_bitstream)
mm_add_test(md5_y4m_test SOURCES md5_y4m_test.cpp LIBS mm_cli_common mm_analysis)
mm_add_test(codec_stream_test SOURCES codec_stream_test.cpp LIBS mm_encoder mm_decoder mm_scene)
mm_add_test(rate_control_test SOURCES rate_control_test.cpp LIBS mm_encoder mm_decoder mm_analysis mm_scene)
mm_add_test(hole_patch_test SOURCES hole_patch_test.cpp LIBS mm_encoder mm_decoder mm_bitstream mm_scene)
mm_add_test(quadtree_rd_test SOURCES quadtree_rd_test.cpp LIBS mm_encoder)
target_include_directories(quadtree_rd_test PRIVATE ${PROJECT_SOURCE_DIR}/encoder/src)
mm_add_test(worker_pool_test SOURCES worker_pool_test.cpp LIBS mm_core)
mm_add_test(simd_kernels_test SOURCES simd_kernels_test.cpp LIBS mm_core)
add_test(NAME simd_kernels_scalar_override COMMAND simd_kernels_test --gtest_filter=SimdKernels.ScalarOverride*)
set_tests_properties(simd_kernels_scalar_override PROPERTIES LABELS unit ENVIRONMENT MMDEC_CPU=scalar)
mm_add_test(lattice_test SOURCES lattice_test.cpp LIBS mm_encoder mm_decoder mm_scene)
mm_add_test(segments_test SOURCES segments_test.cpp LIBS mm_encoder mm_decoder mm_analysis_stream mm_bitstream mm_scene)
mm_add_test(sprite_test SOURCES sprite_test.cpp LIBS mm_encoder mm_decoder mm_scene)
mm_add_test(predicted_keyframe_test SOURCES predicted_keyframe_test.cpp
  LIBS mm_encoder mm_decoder mm_analysis_stream mm_bitstream mm_scene)
# encoder/src/keyframe_chain.h: the encoder's closed-loop keyframes.
target_include_directories(predicted_keyframe_test PRIVATE ${PROJECT_SOURCE_DIR}/encoder/src)
# Frame residuals (RESD, bitstream 2.2): syntax, arithmetic, encoder and decoder agree, mmcat.
mm_add_test(frame_residual_test SOURCES frame_residual_test.cpp
  LIBS mm_encoder mm_decoder mm_analysis mm_bitstream mm_scene)
# Render less (issue 18): frames that were not rendered, missing-pixel masks, sent pixels.
mm_add_test(render_less_test SOURCES render_less_test.cpp LIBS mm_encoder mm_decoder mm_scene)

add_test(NAME antialias_after_morphing COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/antialias_test.sh
  ${CMAKE_RUNTIME_OUTPUT_DIRECTORY} ${CMAKE_CURRENT_BINARY_DIR}/antialias_work)
set_tests_properties(antialias_after_morphing PROPERTIES LABELS "cli" TIMEOUT 300)
add_test(NAME motion_blur COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/motion_blur_test.sh
  ${CMAKE_RUNTIME_OUTPUT_DIRECTORY} ${CMAKE_CURRENT_BINARY_DIR}/motion_blur_work)
set_tests_properties(motion_blur PROPERTIES LABELS "cli" TIMEOUT 300 SKIP_RETURN_CODE 77)
add_test(NAME soft_shadows COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/soft_shadows_test.sh
  ${CMAKE_RUNTIME_OUTPUT_DIRECTORY} ${CMAKE_CURRENT_BINARY_DIR}/soft_shadows_work)
set_tests_properties(soft_shadows PROPERTIES LABELS "example" TIMEOUT 120)
add_test(NAME cli_end_to_end COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/cli_test.sh
  ${CMAKE_RUNTIME_OUTPUT_DIRECTORY} ${CMAKE_CURRENT_BINARY_DIR}/cli_work)
set_tests_properties(cli_end_to_end PROPERTIES LABELS "unit;cli" TIMEOUT 300)
add_test(NAME sprite_cli COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/sprite_cli_test.sh
  ${CMAKE_RUNTIME_OUTPUT_DIRECTORY} ${CMAKE_CURRENT_BINARY_DIR}/sprite_cli_work)
set_tests_properties(sprite_cli PROPERTIES LABELS "cli" TIMEOUT 300 SKIP_RETURN_CODE 77)
add_test(NAME camera_cli COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/camera_cli_test.sh
  ${CMAKE_RUNTIME_OUTPUT_DIRECTORY} ${CMAKE_CURRENT_BINARY_DIR}/camera_cli_work)
set_tests_properties(camera_cli PROPERTIES LABELS "cli" TIMEOUT 300 SKIP_RETURN_CODE 77)

mm_add_test(conformance_test SOURCES conformance_test.cpp LIBS mm_decoder mm_core mm_bitstream mm_analysis_stream
  LABELS conformance)
target_compile_definitions(conformance_test PRIVATE MM_CONFORMANCE_DIR="${PROJECT_SOURCE_DIR}/conformance")
# conformance/planar_fate.h: why a planar block is not drawn, for the coverage test.
target_include_directories(conformance_test PRIVATE ${PROJECT_SOURCE_DIR}/conformance)

mm_add_test(motion_extent_test SOURCES motion_extent_test.cpp LIBS mm_decoder mm_bitstream)
target_compile_definitions(motion_extent_test PRIVATE MM_CONFORMANCE_DIR="${PROJECT_SOURCE_DIR}/conformance")

mm_add_test(stress_test SOURCES stress_test.cpp LIBS mm_encoder mm_analysis_reference mm_decoder mm_scene LABELS stress)
# Block lists of a few bytes that declare huge sizes (spec.md 4.2 and 9),
# under an operator new that counts.
mm_add_test(allocation_bound_test SOURCES allocation_bound_test.cpp LIBS mm_bitstream LABELS stress)

# Fuzz targets (tests/fuzz/, in the manner of dav1d's tests/libfuzzer): each
# is a LLVMFuzzerTestOneInput. Every build links them with a replay driver
# and runs them (ctest -L fuzz) over the conformance streams and the crash
# inputs kept in tests/fuzz/regressions/<target>/. With MM_FUZZ (clang only;
# scripts/fuzz configures build-fuzz/ so, with the libraries instrumented
# too) they are also built as libFuzzer programs.
option(MM_FUZZ "Build the libFuzzer targets (clang only)" OFF)
set(MM_FUZZ_TARGETS fuzz_decoder fuzz_decoder_threads fuzz_decoder_alloc_fail fuzz_block_list
  fuzz_stream_scan fuzz_keyframe fuzz_synthesize fuzz_decoder_pieces fuzz_decoder_pieces_threads fuzz_arith
  fuzz_geometry fuzz_frame_params fuzz_predicted_keyframe)
list(APPEND MM_FUZZ_TARGETS fuzz_frame_residual)
foreach(t IN LISTS MM_FUZZ_TARGETS)
  add_executable(${t}_replay fuzz/${t}.cpp fuzz/replay_main.cpp)
  target_link_libraries(${t}_replay PRIVATE mm_decoder mm_core mm_bitstream)
  mm_project_warnings(${t}_replay)
  add_test(NAME fuzz_replay_${t} COMMAND ${t}_replay ${PROJECT_SOURCE_DIR}/conformance/streams
    ${PROJECT_SOURCE_DIR}/conformance/invalid ${CMAKE_CURRENT_SOURCE_DIR}/fuzz/regressions/${t})
  set_tests_properties(fuzz_replay_${t} PROPERTIES LABELS fuzz TIMEOUT 600)
endforeach()
# Writes the seeds of fuzz_keyframe, fuzz_block_list, fuzz_synthesize,
# fuzz_geometry and fuzz_predicted_keyframe (scripts/fuzz).
add_executable(fuzz_make_seeds fuzz/make_seeds.cpp)
target_link_libraries(fuzz_make_seeds PRIVATE mm_bitstream)
mm_project_warnings(fuzz_make_seeds)

if(MM_FUZZ)
  if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
    message(FATAL_ERROR "MM_FUZZ needs clang (libFuzzer); see scripts/fuzz")
  endif()
  foreach(t IN LISTS MM_FUZZ_TARGETS)
    add_executable(${t} fuzz/${t}.cpp)
    target_link_libraries(${t} PRIVATE mm_decoder mm_core mm_bitstream)
    target_compile_options(${t} PRIVATE -fsanitize=fuzzer,address,undefined -fno-sanitize-recover=undefined)
    target_link_options(${t} PRIVATE -fsanitize=fuzzer,address,undefined)
    mm_project_warnings(${t})
  endforeach()
  add_custom_target(fuzz_targets DEPENDS ${MM_FUZZ_TARGETS} fuzz_make_seeds)
endif()

add_test(NAME second_decoder_matches_conformance COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/second_decoder_test.sh
  ${PROJECT_SOURCE_DIR})
set_tests_properties(second_decoder_matches_conformance PROPERTIES LABELS "conformance" TIMEOUT 600)

# The installed library as players use it (tests/install_test.sh): installs
# this build tree into a temporary prefix, then builds C (pkg-config, shared
# and static) and C++ (CMake find_package) programs against it.
add_test(NAME install_and_link COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/install_test.sh ${PROJECT_SOURCE_DIR}
  ${PROJECT_BINARY_DIR} ${CMAKE_CURRENT_BINARY_DIR}/install_work ${PROJECT_VERSION} ${CMAKE_INSTALL_LIBDIR}
  ${CMAKE_C_COMPILER} ${CMAKE_CXX_COMPILER})
set_tests_properties(install_and_link PROPERTIES LABELS "install" TIMEOUT 300)

if(MM_BUILD_TOOLS)
  # mmplay on a virtual X server, driven by xdotool, checked by screenshots;
  # skipped (77) only when Xvfb is not installed.
  add_test(NAME mmplay_on_xvfb COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/mmplay_test.sh ${CMAKE_RUNTIME_OUTPUT_DIRECTORY}
    ${CMAKE_CURRENT_BINARY_DIR}/mmplay_work ${PROJECT_SOURCE_DIR})
  set_tests_properties(mmplay_on_xvfb PROPERTIES LABELS "cli;player" TIMEOUT 300 SKIP_RETURN_CODE 77)

  # mmdec's Y4M read by ffmpeg and mpv: every frame, the same pixels as its
  # PNGs within the rounding of 8-bit Y'CbCr.
  add_test(NAME y4m_interop COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/interop_test.sh ${CMAKE_RUNTIME_OUTPUT_DIRECTORY}
    ${CMAKE_CURRENT_BINARY_DIR}/interop_work ${PROJECT_SOURCE_DIR})
  set_tests_properties(y4m_interop PROPERTIES LABELS "cli;interop" TIMEOUT 300 SKIP_RETURN_CODE 77)

  # The README's one-line conversions to MP4 (H.264) and MKV (FFV1), run as
  # written there.
  add_test(NAME ffmpeg_mp4_mkv COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/ffmpeg_test.sh ${CMAKE_RUNTIME_OUTPUT_DIRECTORY}
    ${CMAKE_CURRENT_BINARY_DIR}/ffmpeg_work ${PROJECT_SOURCE_DIR})
  set_tests_properties(ffmpeg_mp4_mkv PROPERTIES LABELS "cli;ffmpeg" TIMEOUT 300 SKIP_RETURN_CODE 77)
endif()

# The streaming C API (mmdec_open_stream, mmdec_send_data, mmdec_get_picture):
# encoder streams and the conformance suite sent in pieces.
mm_add_test(streaming_api_test SOURCES streaming_api_test.cpp LIBS mm_encoder mm_decoder mm_bitstream mm_scene)
mm_add_test(streaming_limits_test SOURCES streaming_limits_test.cpp
  LIBS mm_encoder mm_decoder mm_bitstream mm_scene)
mm_add_test(streaming_conformance_test SOURCES streaming_conformance_test.cpp LIBS mm_decoder mm_analysis_stream)
target_compile_definitions(streaming_conformance_test PRIVATE MM_CONFORMANCE_DIR="${PROJECT_SOURCE_DIR}/conformance")

# The Python module (python/morphmap: ctypes over libmmdec) under Debian's
# python3; skipped (77) when it lacks numpy or pytest (scripts/install-deps).
add_test(NAME python_module COMMAND /usr/bin/python3 ${PROJECT_SOURCE_DIR}/python/tests/run.py)
set_tests_properties(python_module PROPERTIES LABELS python TIMEOUT 120 SKIP_RETURN_CODE 77
  ENVIRONMENT "MORPHMAP_LIBMMDEC=$<TARGET_FILE:mmdec_shared>;MORPHMAP_LIBMMENC=$<TARGET_FILE:mmenc_shared>;PYTHONPATH=${PROJECT_SOURCE_DIR}/python;PYTHONDONTWRITEBYTECODE=1;MORPHMAP_CONFORMANCE_DIR=${PROJECT_SOURCE_DIR}/conformance;MORPHMAP_BIN_DIR=${CMAKE_RUNTIME_OUTPUT_DIRECTORY}")

# scripts/mm-slurm-encode on a one-node Slurm cluster started by the test
# itself (slurmctld + slurmd in a temporary directory, auth/none, free local
# ports): the job array's joined stream must be byte-identical to the same
# segments encoded locally + mmcat and to mmenc --jobs. About a minute;
# skipped (77) without Debian's slurm-wlm. ctest -L slurm
add_test(NAME slurm_encode COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/slurm_test.sh ${CMAKE_RUNTIME_OUTPUT_DIRECTORY}
  ${CMAKE_CURRENT_BINARY_DIR}/slurm_work ${PROJECT_SOURCE_DIR})
set_tests_properties(slurm_encode PROPERTIES LABELS "slurm" TIMEOUT 300 SKIP_RETURN_CODE 77)

# The browser player (web/): libmmdec built to WebAssembly by scripts/build-wasm
# (into build-wasm/, or MM_WASM_DIR) and driven in Debian's headless chromium
# by web/test/web_test.js: every conformance stream's MD5s decoded in the
# page's worker, play/pause, a seek's screenshot and a lattice view against
# mmdec's PNGs. The wasm build comes after this configure in CI
# (scripts/run-tests), so the guard is at run time: skipped (77) without the
# wasm build, its node modules, node or chromium. ctest -L web
set(MM_WASM_DIR ${PROJECT_SOURCE_DIR}/build-wasm CACHE PATH "scripts/build-wasm's output directory")
add_test(NAME web_player COMMAND bash ${PROJECT_SOURCE_DIR}/web/test/web_test.sh ${MM_WASM_DIR}
  ${CMAKE_RUNTIME_OUTPUT_DIRECTORY} ${CMAKE_CURRENT_BINARY_DIR}/web_work)
set_tests_properties(web_player PROPERTIES LABELS web TIMEOUT 180 SKIP_RETURN_CODE 77)

if(MM_BUILD_TOOLS)
  # mmplay's walkthrough on a virtual X server: xdotool keys to three camera
  # positions, screenshots equal to mmdec --camera's views there; skipped (77)
  # when Xvfb, xdotool or mmplay (SDL2) is missing.
  add_test(NAME mmplay_walk_on_xvfb COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/mmplay_walk_test.sh
    ${CMAKE_RUNTIME_OUTPUT_DIRECTORY} ${CMAKE_CURRENT_BINARY_DIR}/mmplay_walk_work)
  set_tests_properties(mmplay_walk_on_xvfb PROPERTIES LABELS "cli;player" TIMEOUT 300 SKIP_RETURN_CODE 77)
endif()

# Rendering less (issue 18): render_museum with a pixel mask, its ray count,
# the glossy spheres; mmscene --only-frames and --pixels from the command line.
mm_add_test(scene_subset_test SOURCES scene_subset_test.cpp LIBS mm_scene)
add_test(NAME mmscene_subset_cli COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/mmscene_subset_test.sh
  ${CMAKE_RUNTIME_OUTPUT_DIRECTORY} ${CMAKE_CURRENT_BINARY_DIR}/mmscene_subset_work)
set_tests_properties(mmscene_subset_cli PROPERTIES LABELS cli TIMEOUT 120 SKIP_RETURN_CODE 77)

# Rendering less (issue 18): the render planner (keyframes to render in full,
# unseen pixels of the in-betweens) and mmplan from the command line.
mm_add_test(render_planner_test SOURCES render_planner_test.cpp LIBS mm_encoder mm_scene)
add_test(NAME mmplan_cli COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/mmplan_cli_test.sh
  ${CMAKE_RUNTIME_OUTPUT_DIRECTORY} ${CMAKE_CURRENT_BINARY_DIR}/mmplan_cli_work)
set_tests_properties(mmplan_cli PROPERTIES LABELS cli TIMEOUT 120 SKIP_RETURN_CODE 77)

# mmsparse (issue 18): the whole render-less loop in one command on a small
# glossy walk: fewer pixels rendered, masked pixels exact against the full
# render, a re-run does nothing, an interrupted run resumes, errors explained.
add_test(NAME mmsparse_cli COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/mmsparse_cli_test.sh
  ${CMAKE_RUNTIME_OUTPUT_DIRECTORY} ${CMAKE_CURRENT_BINARY_DIR}/mmsparse_work)
set_tests_properties(mmsparse_cli PROPERTIES LABELS "cli" TIMEOUT 300 SKIP_RETURN_CODE 77)
