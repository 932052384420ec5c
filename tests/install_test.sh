#!/usr/bin/env bash
# The installed decoder library, used from outside the build as a player would:
# `cmake --install` of this build tree into a fresh prefix; its layout (the
# public header only, the soname, mmdec_* the only exported symbols); a C99
# program built with pkg-config against the shared library and, statically,
# against libmmdec.a, decoding every conformance stream to its MD5s; a C++
# program built by a CMake project with find_package(mmdec), its frames
# checked by coreutils' md5sum; mmdec_version() is the project version.
# Usage: install_test.sh SOURCE_DIR BUILD_DIR WORK_DIR VERSION LIBDIR CC CXX
set -euo pipefail
src=$1
build=$2
work=$3
version=$4
libdir_rel=$5
cc=$6
cxx=$7
rm -rf "$work" && mkdir -p "$work" && cd "$work"
fail() { echo "FAIL: $*" >&2; exit 1; }
streams=("$src"/conformance/streams/*.mmv)
[ ${#streams[@]} -gt 0 ] || fail "no conformance streams in $src/conformance/streams"

prefix=$work/prefix
lib=$prefix/$libdir_rel
cmake --install "$build" --prefix "$prefix" > install.log || fail "cmake --install failed: $(cat install.log)"

# Layout: the one public header, both libraries, the soname, pkg-config and
# CMake files.
for f in include/mmdec/mmdec.h "$libdir_rel/libmmdec.a" "$libdir_rel/libmmdec.so" \
  "$libdir_rel/libmmdec.so.$version" "$libdir_rel/pkgconfig/mmdec.pc" "$libdir_rel/cmake/mmdec/mmdecConfig.cmake" \
  "$libdir_rel/cmake/mmdec/mmdecConfigVersion.cmake" "$libdir_rel/cmake/mmdec/mmdecTargets.cmake"; do
  [ -e "$prefix/$f" ] || fail "$f was not installed"
done
headers=$(cd "$prefix/include" && find . -type f | sort)
[ "$headers" = "./mmdec/mmdec.h" ] || fail "headers other than mmdec/mmdec.h installed: $headers"
soname=$(objdump -p "$lib/libmmdec.so" | awk '$1 == "SONAME" { print $2 }')
[[ $soname =~ ^libmmdec\.so\.[0-9]+$ ]] || fail "soname '$soname' carries no ABI version"
[ -e "$lib/$soname" ] || fail "no $soname link installed"

# Dependencies: what a player's packager provides, nothing more.
readelf -d "$lib/libmmdec.so" | awk '/NEEDED/ { gsub(/[][]/, "", $NF); print $NF }' > needed.txt
if grep -vE '^lib(zstd|dav1d|stdc\+\+|gcc_s|c|m|pthread)\.so' needed.txt > extra.txt; then
  fail "libmmdec.so needs libraries beyond zstd, dav1d and the C/C++ runtimes: $(tr '\n' ' ' < extra.txt)"
fi

# Exported symbols: exactly the functions the header declares.
nm -D --defined-only "$lib/libmmdec.so" > dynsym.txt
awk '{ print $NF }' dynsym.txt | sort > exported.txt
grep '^MMDEC_API' "$prefix/include/mmdec/mmdec.h" | grep -o 'mmdec_[a-z_]*(' | tr -d '(' | sort > declared.txt
if grep -v '^mmdec_' exported.txt > stray.txt; then
  fail "libmmdec.so exports symbols other than mmdec_*: $(head -5 stray.txt | tr '\n' ' ')"
fi
diff declared.txt exported.txt > /dev/null ||
  fail "exported symbols differ from the header's functions: $(diff declared.txt exported.txt | tr '\n' ' ')"
# The static library holds the bitstream code as well.
nm -C --defined-only "$lib/libmmdec.a" > archive.txt 2> /dev/null
grep -q ' T mm::bs::' archive.txt || fail "libmmdec.a lacks the bitstream code"

# pkg-config.
export PKG_CONFIG_PATH=$lib/pkgconfig
[ "$(pkg-config --modversion mmdec)" = "$version" ] || fail "mmdec.pc says version $(pkg-config --modversion mmdec)"
static_libs=$(pkg-config --static --libs mmdec)
for l in -ldav1d -lzstd; do
  [[ " $static_libs " == *" $l "* ]] || fail "pkg-config --static --libs mmdec lacks $l: $static_libs"
done

# check_streams PROGRAM...: MD5s of every frame of every conformance stream.
check_streams() {
  local s name
  for s in "${streams[@]}"; do
    name=$(basename "$s" .mmv)
    "$@" "$s" > "$name.md5" || fail "$* failed on $name"
    cmp -s "$name.md5" "$src/conformance/md5/$name.md5" || fail "$* decodes $name differently from conformance/md5"
  done
  [ "$("$@" --version)" = "$version" ] || fail "mmdec_version() is '$("$@" --version)', not $version"
  if "$@" "$src/conformance/invalid/truncated.mmv" > /dev/null 2> err.txt; then fail "$* accepted a truncated stream"; fi
  grep -qxF "$(cat "$src/conformance/invalid/truncated.error")" err.txt ||
    fail "$*: the error for a truncated stream is '$(cat err.txt)'"
}

# A C99 program against the shared library (no rpath: LD_LIBRARY_PATH).
read -ra cflags <<< "$(pkg-config --cflags mmdec)"
read -ra libs <<< "$(pkg-config --libs mmdec)"
"$cc" -std=c99 -Wall -Wextra -Wpedantic -Werror "${cflags[@]}" "$src/tests/install/decode_md5.c" -o decode_md5_shared \
  "${libs[@]}"
grep -q "NEEDED *$soname" <(objdump -p decode_md5_shared) || fail "decode_md5_shared does not need $soname"
export LD_LIBRARY_PATH=$lib
grep -q "$soname => $lib/" <(ldd decode_md5_shared) || fail "decode_md5_shared does not load $lib/$soname"
check_streams ./decode_md5_shared
unset LD_LIBRARY_PATH
echo "install_test: C99 + libmmdec.so: ${#streams[@]} conformance streams match"

# The same program linked statically with libmmdec.a (its dependencies as
# pkg-config --static lists them).
read -ra static <<< "$static_libs"
static=("${static[@]/#-lmmdec/-l:libmmdec.a}")
"$cc" -std=c99 -Wall -Wextra -Wpedantic -Werror "${cflags[@]}" "$src/tests/install/decode_md5.c" -o decode_md5_static \
  "${static[@]}"
if grep -q "NEEDED *libmmdec" <(objdump -p decode_md5_static); then fail "decode_md5_static still needs libmmdec.so"; fi
check_streams ./decode_md5_static
echo "install_test: C99 + libmmdec.a: ${#streams[@]} conformance streams match"

# A CMake project: find_package(mmdec), C++, both targets. Each frame's bytes
# are hashed by md5sum, apart from any code of this project.
generator=()
command -v ninja > /dev/null && generator=(-G Ninja)
cmake -S "$src/tests/install/consumer" -B consumer "${generator[@]}" -DCMAKE_BUILD_TYPE=Release \
  -DCMAKE_CXX_COMPILER="$cxx" -DCMAKE_PREFIX_PATH="$prefix" -DMMDEC_EXPECTED_VERSION="$version" > consumer.log 2>&1 ||
  fail "configuring the CMake consumer failed: $(tail -20 consumer.log)"
cmake --build consumer > consumer_build.log 2>&1 || fail "building the CMake consumer failed: $(tail -20 consumer_build.log)"
grep -q "$soname => $lib/" <(ldd consumer/consumer_shared) || fail "consumer_shared does not load $lib/$soname"
if grep -q "NEEDED *libmmdec" <(objdump -p consumer/consumer_static); then fail "consumer_static needs libmmdec.so"; fi
for kind in shared static; do
  for name in av1_orbit_quadratic lossless_slide_linear three_source_lattice odd_3x5; do
    read -r w h n < <("consumer/consumer_$kind" "$src/conformance/streams/$name.mmv" frames.rgb) ||
      fail "consumer_$kind failed on $name"
    rm -rf split && mkdir split
    split -b $((w * h * 3)) -d -a 6 frames.rgb split/
    [ "$(ls split | wc -l)" -eq "$n" ] || fail "consumer_$kind wrote $(ls split | wc -l) frames of $name, not $n"
    i=0
    for f in split/*; do
      echo "$(md5sum < "$f" | cut -d' ' -f1)  $i"
      i=$((i + 1))
    done > "$name.$kind.md5"
    cmp -s "$name.$kind.md5" "$src/conformance/md5/$name.md5" || fail "consumer_$kind decodes $name differently"
  done
done
echo "install_test: CMake find_package(mmdec) $version, C++, mmdec::mmdec and mmdec::mmdec_static match"
echo "install_test: exported symbols: $(tr '\n' ' ' < exported.txt)"
echo "install_test: all checks passed"
