#!/usr/bin/env bash
# Anti-aliasing after morphing (paper 3.3, mmdec --downsample): encoding
# unfiltered renders at twice the size and filtering after the in-betweens
# are made must beat morphing anti-aliased renders, measured against the
# anti-aliased renders (2 x 2 supersampling at the output size).
# Usage: antialias_test.sh BIN_DIR WORK_DIR
set -euo pipefail
bin=$1
work=$2
rm -rf "$work" && mkdir -p "$work" && cd "$work"
fail() { echo "FAIL: $*" >&2; exit 1; }

"$bin/mmscene" --path orbit --frames 9 --size 192x128 -o sharp >/dev/null
"$bin/mmscene" --path orbit --frames 9 --size 96x64 --supersample 2 -o smooth >/dev/null
"$bin/mmenc" sharp/transforms.json -o sharp.mmv --keyint 8 --lossless --no-patches -q
"$bin/mmenc" smooth/transforms.json -o smooth.mmv --keyint 8 --lossless --no-patches -q
after=$("$bin/mmdec" sharp.mmv --downsample 2 --psnr smooth/transforms.json -q)
before=$("$bin/mmdec" smooth.mmv --psnr smooth/transforms.json -q)
echo "filtered after morphing: $after"
echo "morphed filtered frames: $before"
keys=$(sed -E 's/.*keyframes ([0-9.]+|inf) dB.*/\1/' <<<"$after")
a=$(sed -E 's/.*in-betweens ([0-9.]+) dB.*/\1/' <<<"$after")
b=$(sed -E 's/.*in-betweens ([0-9.]+) dB.*/\1/' <<<"$before")
# The box filter of the 2x render is the supersampled render up to rounding
# (one level at most per sample, averaged in bytes instead of linear floats).
awk -v k="$keys" 'BEGIN { exit !(k >= 45) }' || fail "downsampled keyframes are $keys dB from the supersampled renders"
awk -v a="$a" -v b="$b" 'BEGIN { exit !(a > b + 0.5) }' || fail "filtering after morphing ($a dB) does not beat morphing filtered frames ($b dB)"

# Errors: a factor that does not divide the frame, and hashes of filtered pictures.
if "$bin/mmdec" sharp.mmv --downsample 5 -o never -q 2> err.txt; then fail "--downsample 5 accepted for 192x128"; fi
grep -q "does not divide" err.txt || fail "bad factor not explained: $(cat err.txt)"
if "$bin/mmdec" sharp.mmv --downsample 2 --md5 -q > /dev/null 2> err.txt; then fail "--md5 with --downsample accepted"; fi
echo "antialias_test: all checks passed"
