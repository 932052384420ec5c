#!/usr/bin/env bash
# Motion blur (paper 4.2, mmdec --motion-blur N): N views spread over each
# frame's exposure, averaged, against the reference made by averaging N
# rendered sub-frames (mmscene on the same path N times finer, ffmpeg tmix).
# Usage: motion_blur_test.sh BIN_DIR WORK_DIR
set -euo pipefail
bin=$1
work=$2
rm -rf "$work" && mkdir -p "$work" && cd "$work"
fail() { echo "FAIL: $*" >&2; exit 1; }
command -v ffmpeg >/dev/null || { echo "ffmpeg not installed: skipping" >&2; exit 77; }

n=5  # odd, so frame i's sub-frames are fine frames 5i-2 .. 5i+2
"$bin/mmscene" --path orbit --frames 9 --size 160x96 -o coarse >/dev/null
t0=$(date +%s.%N)
"$bin/mmscene" --path orbit --frames $((8 * n + 1)) --size 160x96 -o fine >/dev/null
t1=$(date +%s.%N)
# tmix output k is the mean of fine frames k-4 .. k: frame i's is 5i+2.
ffmpeg -hide_banner -loglevel error -framerate 30 -i fine/images/frame_%05d.png -vf tmix=frames=$n \
  -start_number 0 mixed_%06d.png
cp -r coarse reference
for i in 1 2 3 4 5 6 7; do
  cp "mixed_$(printf %06d $((n * i + 2))).png" "reference/images/frame_$(printf %05d "$i").png"
done
"$bin/mmenc" coarse/transforms.json -o coarse.mmv --keyint 8 --lossless --no-patches --motion trajectory -q
plain=$("$bin/mmdec" coarse.mmv --psnr reference/transforms.json --frames 1:7 -q)
t2=$(date +%s.%N)
blurred=$("$bin/mmdec" coarse.mmv --motion-blur $n --psnr reference/transforms.json --frames 1:7 -q)
t3=$(date +%s.%N)
a=$(sed -E 's/.*PSNR ([0-9.]+) dB.*/\1/' <<<"$blurred")
b=$(sed -E 's/.*PSNR ([0-9.]+) dB.*/\1/' <<<"$plain")
echo "against $n averaged renders per frame: motion blur $a dB, no blur $b dB"
awk -v t0="$t0" -v t1="$t1" -v t2="$t2" -v t3="$t3" -v n=$n 'BEGIN {
  printf "rendering the %d sub-frames: %.2f s; decoding 7 blurred frames (%d views each): %.2f s\n",
    8 * n + 1, t1 - t0, n, t3 - t2 }'
awk -v a="$a" -v b="$b" 'BEGIN { exit !(a > b + 1) }' || fail "motion blur ($a dB) is not clearly closer to the reference than no blur ($b dB)"
echo "motion_blur_test: all checks passed"
