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
target_link_libraries(mmscene PRIVATE mm_scene_writer CLI11::CLI11)
mm_project_warnings(mmscene)
