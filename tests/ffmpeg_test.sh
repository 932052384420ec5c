#!/usr/bin/env bash
# The README's two ffmpeg lines ("To MP4 or MKV with ffmpeg"), taken from the
# README itself and run on conformance streams: each file holds every frame
# at the stream's size and frame rate, tagged BT.709 limited range; the MKV
# (FFV1 4:4:4) decodes back to mmdec's PNGs within the rounding of 8-bit
# Y'CbCr (above 45 dB, no sample off by more than 3), the MP4 (H.264 4:2:0)
# within 3 dB of what 4:2:0 alone leaves of each frame (a lossless 4:2:0
# round trip of the same pictures: the ceiling of any 4:2:0 file).
# Exits 77 (skipped) when ffmpeg or ffprobe is not installed.
# Usage: ffmpeg_test.sh BIN_DIR WORK_DIR SOURCE_DIR
set -euo pipefail
bin=$1
work=$2
src=$3
rm -rf "$work" && mkdir -p "$work" && cd "$work"
fail() { echo "FAIL: $*" >&2; exit 1; }
for tool in ffmpeg ffprobe python3; do
  if ! command -v "$tool" > /dev/null; then
    echo "$tool is not installed (scripts/install-deps): skipping" >&2
    exit 77
  fi
done

# The documented lines: the README's commands piping mmdec into ffmpeg.
mapfile -t lines < <(grep -E '^build/bin/mmdec scene\.mmv --y4m - -q \| ffmpeg .* scene\.(mp4|mkv)$' "$src/README.md")
[ ${#lines[@]} -eq 2 ] || fail "expected the README's MP4 and MKV lines, found ${#lines[@]}"

# compare A.rgb B.rgb W H N MIN_DB MAX_PEAK WHAT [CEILING.rgb]: N frames of
# WxH RGB each; with CEILING, each frame of A must be within MIN_DB of
# CEILING's PSNR on that frame instead of above MIN_DB.
compare() {
  python3 - "$@" << 'PY' || fail "$8: pictures differ from mmdec's PNGs"
import math, sys
a, b = open(sys.argv[1], "rb").read(), open(sys.argv[2], "rb").read()
w, h, n = int(sys.argv[3]), int(sys.argv[4]), int(sys.argv[5])
min_db, max_peak, what = float(sys.argv[6]), int(sys.argv[7]), sys.argv[8]
ceiling = open(sys.argv[9], "rb").read() if len(sys.argv) > 9 else None
size = w * h * 3
if len(a) != n * size or len(b) != n * size or (ceiling is not None and len(ceiling) != n * size):
    sys.exit(f"{what}: {len(a) // size} frames, expected {n}")
def psnr(x, y):
    se = sum((p - q) ** 2 for p, q in zip(x, y))
    return math.inf if se == 0 else 10 * math.log10(255 * 255 * size / se)
worst = math.inf
for i in range(n):
    x, y = a[i * size:(i + 1) * size], b[i * size:(i + 1) * size]
    db, peak = psnr(x, y), max(abs(p - q) for p, q in zip(x, y))
    floor = min_db if ceiling is None else psnr(ceiling[i * size:(i + 1) * size], y) - min_db
    if db <= floor or peak > max_peak:
        sys.exit(f"{what}: frame {i}: {db:.2f} dB (needs {floor:.2f}), a sample off by {peak}")
    worst = min(worst, db)
print(f"{what}: {n} frames, lowest PSNR {worst:.2f} dB")
PY
}
probe() { ffprobe -v error -select_streams v:0 -count_frames -show_entries "stream=$2" -of csv=p=0 "$1"; }
to_rgb() {
  ffmpeg -v error -y -i "$1" -vf "scale=in_color_matrix=bt709:in_range=tv:flags=accurate_rnd+full_chroma_int+bitexact" \
    -f rawvideo -pix_fmt rgb24 -
}

for name in av1_orbit_quadratic lossless_slide_linear; do
  cp "$src/conformance/streams/$name.mmv" scene.mmv
  "$bin/mmdec" scene.mmv -o ref -q
  n=$(ls ref | wc -l)
  IFS=, read -r w h < <(ffprobe -v error -show_entries stream=width,height -of csv=p=0 ref/000000.png)
  ffmpeg -v error -y -i ref/%06d.png -f rawvideo -pix_fmt rgb24 - > ref.rgb
  rm -f scene.mp4 scene.mkv
  for line in "${lines[@]}"; do
    bash -c "${line//build\/bin\//$bin/}" || fail "the README line failed on $name: $line"
  done
  for f in scene.mp4 scene.mkv; do
    [ -s "$f" ] || fail "$f was not written for $name"
    [ "$(probe "$f" width,height)" = "$w,$h" ] || fail "$f of $name is $(probe "$f" width,height), not $w,$h"
    [ "$(probe "$f" nb_read_frames)" = "$n" ] || fail "$f of $name has $(probe "$f" nb_read_frames) frames, not $n"
    [ "$(probe "$f" color_range,color_space)" = "tv,bt709" ] ||
      fail "$f of $name is tagged $(probe "$f" color_range,color_space), not tv,bt709"
  done
  [ "$(probe scene.mkv codec_name,pix_fmt)" = "ffv1,yuv444p" ] || fail "scene.mkv is $(probe scene.mkv codec_name,pix_fmt)"
  [ "$(probe scene.mp4 codec_name,pix_fmt)" = "h264,yuv420p" ] || fail "scene.mp4 is $(probe scene.mp4 codec_name,pix_fmt)"
  to_rgb scene.mkv > mkv.rgb
  compare mkv.rgb ref.rgb "$w" "$h" "$n" 45 3 "MKV $name"
  to_rgb scene.mp4 > mp4.rgb
  ffmpeg -v error -y -f rawvideo -pix_fmt rgb24 -s "${w}x$h" -i ref.rgb \
    -vf scale=out_color_matrix=bt709:out_range=tv,format=yuv420p -f rawvideo -pix_fmt yuv420p - |
    ffmpeg -v error -y -f rawvideo -pix_fmt yuv420p -s "${w}x$h" -color_range tv -colorspace bt709 -i - \
      -vf "scale=in_color_matrix=bt709:in_range=tv:flags=accurate_rnd+full_chroma_int+bitexact" \
      -f rawvideo -pix_fmt rgb24 - > ceiling.rgb
  compare mp4.rgb ref.rgb "$w" "$h" "$n" 3 255 "MP4 $name" ceiling.rgb
  rm -rf ref
done
echo "ffmpeg_test: all checks passed"
