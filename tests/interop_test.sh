#!/usr/bin/env bash
# mmdec's Y4M into other programs: `mmdec STREAM --y4m - | ffmpeg -i -` and
# `| mpv -` read every frame and turn it back into the RGB of mmdec's own PNG
# output within the rounding of 8-bit limited-range Y'CbCr 4:4:4 (every frame
# above 45 dB PSNR, no sample off by more than 3). Y4M cannot say which
# matrix its Y'CbCr uses, and both programs guess BT.601 for frames this
# small, so they are told BT.709 (see README, "Playing a stream").
# Exits 77 (skipped) when ffmpeg or mpv is not installed.
# Usage: interop_test.sh BIN_DIR WORK_DIR SOURCE_DIR
set -euo pipefail
bin=$1
work=$2
src=$3
rm -rf "$work" && mkdir -p "$work" && cd "$work"
fail() { echo "FAIL: $*" >&2; exit 1; }
for tool in ffmpeg ffprobe mpv python3; do
  if ! command -v "$tool" > /dev/null; then
    echo "$tool is not installed (scripts/install-deps): skipping" >&2
    exit 77
  fi
done

# compare A.rgb B.rgb W H N WHAT: N frames of WxH RGB each, frame by frame.
compare() {
  python3 - "$@" << 'EOF' || fail "$6: pictures differ from mmdec's PNGs"
import math, sys
a, b = open(sys.argv[1], "rb").read(), open(sys.argv[2], "rb").read()
w, h, n, what = int(sys.argv[3]), int(sys.argv[4]), int(sys.argv[5]), sys.argv[6]
size = w * h * 3
if len(a) != n * size or len(b) != n * size:
    sys.exit(f"{what}: {len(a) // size} frames, expected {n}")
worst = math.inf
for i in range(n):
    x, y = a[i * size:(i + 1) * size], b[i * size:(i + 1) * size]
    se = sum((p - q) ** 2 for p, q in zip(x, y))
    peak = max(abs(p - q) for p, q in zip(x, y))
    psnr = math.inf if se == 0 else 10 * math.log10(255 * 255 * size / se)
    if psnr <= 45 or peak > 3:
        sys.exit(f"{what}: frame {i}: {psnr:.2f} dB, a sample off by {peak}")
    worst = min(worst, psnr)
print(f"{what}: {n} frames, lowest PSNR {worst:.2f} dB")
EOF
}
rgb_of() { ffmpeg -v error -y "$@" -f rawvideo -pix_fmt rgb24 -; }

for name in av1_orbit_quadratic lossless_slide_linear odd_3x5; do
  stream=$src/conformance/streams/$name.mmv
  "$bin/mmdec" "$stream" -o "$name.png" -q
  n=$(ls "$name.png" | wc -l)
  IFS=, read -r w h < <(ffprobe -v error -show_entries stream=width,height -of csv=p=0 "$name.png/000000.png")
  rgb_of -i "$name.png/%06d.png" > "$name.ref.rgb"

  # ffmpeg: reads the pipe, converts with the BT.709 limited-range matrix.
  "$bin/mmdec" "$stream" --y4m - -q | rgb_of -f yuv4mpegpipe -i - \
    -vf "scale=in_color_matrix=bt709:in_range=tv:flags=accurate_rnd+full_chroma_int+bitexact" > "$name.ffmpeg.rgb" ||
    fail "ffmpeg could not read mmdec's Y4M of $name"
  compare "$name.ffmpeg.rgb" "$name.ref.rgb" "$w" "$h" "$n" "ffmpeg $name"

  # mpv: plays the pipe to the end, writing each frame it shows as a PNG.
  "$bin/mmdec" "$stream" --y4m - -q | mpv --no-config --ao=null --untimed --framedrop=no --vo=image \
    --vo-image-format=png --vo-image-outdir="$name.mpv" --vf=format=colormatrix=bt.709:colorlevels=limited - \
    > "$name.mpv.log" 2>&1 || fail "mpv failed on mmdec's Y4M of $name: $(tail -5 "$name.mpv.log")"
  grep -q "(End of file)" "$name.mpv.log" || fail "mpv did not play $name to its end: $(tail -5 "$name.mpv.log")"
  [ "$(ls "$name.mpv" | wc -l)" -eq "$n" ] || fail "mpv showed $(ls "$name.mpv" | wc -l) frames of $name, not $n"
  rgb_of -i "$name.mpv/%08d.png" > "$name.mpv.rgb"
  compare "$name.mpv.rgb" "$name.ref.rgb" "$w" "$h" "$n" "mpv $name"
done
echo "interop_test: all checks passed"
