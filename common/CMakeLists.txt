# Plain data types shared by the scene renderer, the encoder and the tools:
# images, depth maps and pinhole cameras. Header-only; needs only GLM.
add_library(mm_common INTERFACE)
target_include_directories(mm_common INTERFACE ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(mm_common INTERFACE glm::glm)
