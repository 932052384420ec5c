# Command-line programs, one file each, thin over the libraries. The helper
# libraries here are the only code that touches OpenImageIO.
add_library(mm_imageio STATIC io/image_io.cpp)
target_include_directories(mm_imageio PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(mm_imageio PUBLIC mm_common PRIVATE OpenImageIO::OpenImageIO)
mm_project_warnings(mm_imageio)

add_library(mm_input STATIC input/sequence_reader.cpp)
target_include_directories(mm_input PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(mm_input PUBLIC mm_common PRIVATE mm_imageio nlohmann_json::nlohmann_json)
mm_project_warnings(mm_input)

add_library(mm_scene_writer STATIC scene_writer/scene_writer.cpp)
target_include_directories(mm_scene_writer PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(mm_scene_writer PUBLIC mm_scene PRIVATE mm_imageio nlohmann_json::nlohmann_json)
mm_project_warnings(mm_scene_writer)

add_executable(mmscene mmscene.cpp)
target_link_libraries(mmscene PRIVATE mm_scene_writer mm_input mm_imageio CLI11::CLI11 nlohmann_json::nlohmann_json)
mm_project_warnings(mmscene)

# On the public C API only (motion blur, downsampling, Y4M output).
add_library(mm_cli_common STATIC common/downsample.cpp common/motion_blur.cpp
  common/y4m_writer.cpp)
target_include_directories(mm_cli_common PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(mm_cli_common PUBLIC mm_image mm_decoder)
mm_project_warnings(mm_cli_common)

add_executable(mmenc mmenc.cpp mmenc_options.cpp mmenc_jobs.cpp)
target_link_libraries(mmenc PRIVATE mm_encoder mm_input mm_imageio mm_bitstream CLI11::CLI11 nlohmann_json::nlohmann_json
  Threads::Threads)
mm_project_warnings(mmenc)

# Which frames to render in full and which pixels of the others (issue 18),
# from cameras and depth alone.
add_executable(mmplan mmplan.cpp)
target_link_libraries(mmplan PRIVATE mm_encoder mm_input mm_imageio CLI11::CLI11 nlohmann_json::nlohmann_json)
mm_project_warnings(mmplan)

add_executable(mmdec mmdec.cpp mmdec_options.cpp)
target_link_libraries(mmdec PRIVATE mm_decoder mm_cli_common mm_input mm_imageio mm_analysis_stream CLI11::CLI11
  nlohmann_json::nlohmann_json)
mm_project_warnings(mmdec)

add_executable(mmcat mmcat.cpp)
target_link_libraries(mmcat PRIVATE mm_bitstream mm_imageio CLI11::CLI11)
mm_project_warnings(mmcat)

# mmplay: a player on the public C API alone (libmmdec.so, <mmdec/mmdec.h>),
# built when SDL2 is installed (Debian: libsdl2-dev).
find_package(SDL2 CONFIG QUIET)
if(TARGET SDL2::SDL2)
  add_executable(mmplay mmplay.cpp mmplay_walk.cpp)
  target_link_libraries(mmplay PRIVATE mmdec::mmdec SDL2::SDL2 CLI11::CLI11 nlohmann_json::nlohmann_json)
  mm_project_warnings(mmplay)
else()
  message(STATUS "SDL2 not found: mmplay is not built")
endif()

# mmsparse (issue 18): the render-less loop in one command, a Python 3 script
# (standard library only) beside the tools it calls. Copied at configure time,
# and again whenever tools/mmsparse.py changes (cmake re-runs).
configure_file(mmsparse.py ${CMAKE_RUNTIME_OUTPUT_DIRECTORY}/mmsparse COPYONLY
  FILE_PERMISSIONS OWNER_READ OWNER_WRITE OWNER_EXECUTE GROUP_READ GROUP_EXECUTE WORLD_READ WORLD_EXECUTE)
