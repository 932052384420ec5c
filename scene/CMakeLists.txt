# mmscene's renderer as a library, so tests and benchmarks render frames in
# memory without going through files.
add_library(mm_scene STATIC
  src/camera_path.cpp
  src/museum.cpp
  src/primitives.cpp
  src/render.cpp
  src/textures.cpp)
target_include_directories(mm_scene PUBLIC include PRIVATE src)
target_link_libraries(mm_scene PUBLIC mm_common PRIVATE Threads::Threads)
mm_project_warnings(mm_scene)
