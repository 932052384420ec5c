# mm_codec_library(name SOURCES ...): one layer of libmmdec (bitstream, core,
# decoder). Its sources are compiled once, into the OBJECT library
# <name>_objects (position independent, symbols hidden), which carries the
# usage requirements. <name> is a static archive of those objects for the
# project's own programs; packaging/ builds the installed libmmdec.so and
# libmmdec.a from the very same objects.
function(mm_codec_library name)
  cmake_parse_arguments(L "" "" "SOURCES" ${ARGN})
  add_library(${name}_objects OBJECT ${L_SOURCES})
  set_target_properties(${name}_objects PROPERTIES POSITION_INDEPENDENT_CODE ON CXX_VISIBILITY_PRESET hidden
    C_VISIBILITY_PRESET hidden VISIBILITY_INLINES_HIDDEN ON)
  mm_project_warnings(${name}_objects)
  add_library(${name} STATIC)
  target_link_libraries(${name} PUBLIC ${name}_objects)
endfunction()
