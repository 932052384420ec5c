# Plain data types shared across layers. mm_image (images and depth maps) has
# no dependencies, so even the decoder may use it; mm_common adds the pinhole
# camera convention, which needs GLM.
add_library(mm_image INTERFACE)
target_include_directories(mm_image INTERFACE ${CMAKE_CURRENT_SOURCE_DIR}/include)

if(NOT MM_DECODER_ONLY)
  find_package(glm REQUIRED)
  add_library(mm_common INTERFACE)
  target_link_libraries(mm_common INTERFACE mm_image glm::glm)
endif()
