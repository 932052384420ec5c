# The installable decoder library: libmmdec.so (soname libmmdec.so.<ABI>) and
# libmmdec.a, each holding the decoder and the bitstream code it needs, the
# public header mmdec/mmdec.h, a pkg-config file and a CMake package
# (find_package(mmdec): mmdec::mmdec, the shared library, and
# mmdec::mmdec_static).
#
# Both are linked from the objects of the layers' OBJECT libraries
# (mm_codec_library in cmake/codec_library.cmake): the sources are compiled
# once, position independent with hidden symbols, and the project's own
# programs link archives of the same objects. Only MMDEC_API functions are
# exported.
include(GNUInstallDirs)
include(CMakePackageConfigHelpers)

# The ABI version of the C API (the soname): bump it on any incompatible
# change to decoder/include/mmdec/mmdec.h (a changed struct layout, a removed
# or changed function). Adding a function keeps it.
set(MMDEC_ABI_VERSION 1)

find_package(PkgConfig REQUIRED)
pkg_check_modules(MMDEC_DEPS REQUIRED IMPORTED_TARGET dav1d libzstd)

# As sources, not as linked targets: the installed targets' link interface
# then names only what an installed package can provide (dav1d, zstd).
set(mmdec_objects $<TARGET_OBJECTS:mm_decoder_objects> $<TARGET_OBJECTS:mm_core_objects>
  $<TARGET_OBJECTS:mm_bitstream_objects>)
set(mmdec_public_include ${PROJECT_SOURCE_DIR}/decoder/include)

add_library(mmdec_shared SHARED ${mmdec_objects})
add_library(mmdec_static STATIC ${mmdec_objects})
foreach(t mmdec_shared mmdec_static)
  target_link_libraries(${t} PRIVATE PkgConfig::MMDEC_DEPS)
  target_include_directories(${t} INTERFACE $<BUILD_INTERFACE:${mmdec_public_include}>
    $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
  set_target_properties(${t} PROPERTIES OUTPUT_NAME mmdec)
endforeach()
# The dynamic symbol table holds mmdec_* and nothing else: the version script
# also hides what -fvisibility=hidden cannot (template instantiations of
# libstdc++ types, anything from a static dependency).
set_target_properties(mmdec_shared PROPERTIES EXPORT_NAME mmdec VERSION ${PROJECT_VERSION}
  SOVERSION ${MMDEC_ABI_VERSION} LINK_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/mmdec.map)
target_link_options(mmdec_shared PRIVATE "LINKER:--version-script=${CMAKE_CURRENT_SOURCE_DIR}/mmdec.map"
  "LINKER:--exclude-libs,ALL")
# Every symbol the library needs is resolved by its own dependencies (not in
# sanitizer builds: their runtime comes with the executable).
if(NOT CMAKE_CXX_FLAGS MATCHES "-fsanitize")
  target_link_options(mmdec_shared PRIVATE "LINKER:--no-undefined")
endif()
set_target_properties(mmdec_static PROPERTIES EXPORT_NAME mmdec_static)
# What a program inside this build links to use only the public API.
add_library(mmdec::mmdec ALIAS mmdec_shared)
add_library(mmdec::mmdec_static ALIAS mmdec_static)

# Installation (cmake --install BUILD --prefix P). Everything lands under the
# prefix given at install time: the .pc and CMake files locate the prefix
# from their own path.
set(mmdec_cmake_dir ${CMAKE_INSTALL_LIBDIR}/cmake/mmdec)
install(TARGETS mmdec_shared mmdec_static EXPORT mmdecTargets
  LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR}
  ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
  RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
install(FILES ${mmdec_public_include}/mmdec/mmdec.h DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/mmdec)
install(EXPORT mmdecTargets NAMESPACE mmdec:: DESTINATION ${mmdec_cmake_dir})
configure_package_config_file(mmdecConfig.cmake.in ${CMAKE_CURRENT_BINARY_DIR}/mmdecConfig.cmake
  INSTALL_DESTINATION ${mmdec_cmake_dir})
write_basic_package_version_file(${CMAKE_CURRENT_BINARY_DIR}/mmdecConfigVersion.cmake
  VERSION ${PROJECT_VERSION} COMPATIBILITY SameMajorVersion)
install(FILES ${CMAKE_CURRENT_BINARY_DIR}/mmdecConfig.cmake ${CMAKE_CURRENT_BINARY_DIR}/mmdecConfigVersion.cmake
  DESTINATION ${mmdec_cmake_dir})

# pkg-config: prefix relative to the .pc file's own directory.
file(RELATIVE_PATH MMDEC_PC_PREFIX "/p/${CMAKE_INSTALL_LIBDIR}/pkgconfig" "/p")
string(REGEX REPLACE "/$" "" MMDEC_PC_PREFIX "${MMDEC_PC_PREFIX}")
configure_file(mmdec.pc.in ${CMAKE_CURRENT_BINARY_DIR}/mmdec.pc @ONLY)
install(FILES ${CMAKE_CURRENT_BINARY_DIR}/mmdec.pc DESTINATION ${CMAKE_INSTALL_LIBDIR}/pkgconfig)
