#!/usr/bin/env bash
# Motion blur (paper 4.2, mmdec --motion-blur N): N views spread over each
# frame's exposure, averaged, against the reference made by averaging N
# rendered sub-frames (mmscene on the same path N times finer, ffmpeg tmix).
# Then --motion-blur auto on a camera that stands still, then orbits: N = 1
# while still, larger while moving, within 0.5 dB of the best fixed N tried
# with fewer views.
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

# --- Adaptive N (--motion-blur auto). A sequence that stands still, then
# orbits: coarse frames 0-4 are fine frame 0, coarse frame 4 + k is fine
# frame m k (m = 9 fine frames per coarse step). The reference of coarse
# frame i is the mean of the m fine renders spread over its exposure
# (clamped to the sequence's ends, as mmdec clamps): a still frame is fine
# frame 0 itself.
m=9
still=4
moving=8
t6=$(date +%s.%N)
"$bin/mmscene" --path orbit --frames $((moving * m + 1)) --size 160x96 -o vfine >/dev/null
t7=$(date +%s.%N)
python3 - "$m" "$still" "$moving" <<'PY'
import json, os, sys
m, still, moving = map(int, sys.argv[1:])
doc = json.load(open("vfine/transforms.json"))
fine = doc["frames"]
picks = [0] * still + [m * k for k in range(moving + 1)]
last = m * moving
for name in ("vcoarse", "vref"):
    os.makedirs(name, exist_ok=True)
    out = dict(doc)
    out["frames"] = []
    for i, f in enumerate(picks):
        e = dict(fine[f])
        for key in ("file_path", "depth_file_path"):
            e[key] = "../vfine/" + fine[f][key]
        if name == "vref":
            e["file_path"] = "images/%05d.png" % i
        out["frames"].append(e)
    json.dump(out, open(name + "/transforms.json", "w"), indent=1)
# The fine frames behind each coarse frame's exposure: coarse time p maps to
# fine time linearly between coarse frames.
def fine_at(p):
    p = min(max(p, 0.0), len(picks) - 1.0)
    j = min(int(p), len(picks) - 2)
    return picks[j] + (picks[j + 1] - picks[j]) * (p - j)
with open("vref/lists.txt", "w") as lists:
    for i in range(len(picks)):
        ks = [min(last, max(0, round(fine_at(i - 0.5 + (j + 0.5) / m)))) for j in range(m)]
        lists.write(" ".join(str(k) for k in ks) + "\n")
PY
mkdir -p vref/images
i=0
while read -r ks; do
  args=()
  for k in $ks; do args+=(-i "vfine/images/frame_$(printf %05d "$k").png"); done
  ffmpeg -nostdin -hide_banner -loglevel error "${args[@]}" -filter_complex "mix=inputs=$m" -frames:v 1 \
    "vref/images/$(printf %05d $i).png"
  i=$((i + 1))
done <vref/lists.txt
frames=$((still + moving + 1))
"$bin/mmenc" vcoarse/transforms.json -o vary.mmv --keyint 8 --lossless --no-patches --motion trajectory -q
range="0:$((frames - 2))"  # the last frame's exposure runs past the sequence
best=0
best_n=0
best_views=0
for n in 1 2 4 8 12 16; do
  out=$("$bin/mmdec" vary.mmv --motion-blur $n --psnr vref/transforms.json --frames "$range")
  p=$(sed -nE 's/.*PSNR ([0-9.]+) dB.*/\1/p' <<<"$out")
  echo "fixed N = $n: $p dB ($((n * (frames - 1))) views)"
  if awk -v a="$p" -v b="$best" 'BEGIN { exit !(a > b) }'; then best=$p best_n=$n best_views=$((n * (frames - 1))); fi
done
t4=$(date +%s.%N)
out=$("$bin/mmdec" vary.mmv --motion-blur auto --psnr vref/transforms.json --frames "$range" --json auto.json)
t5=$(date +%s.%N)
auto=$(sed -nE 's/.*PSNR ([0-9.]+) dB.*/\1/p' <<<"$out")
views=$(sed -nE 's/.*motion blur: ([0-9]+) views.*/\1/p' <<<"$out")
read -r n_still n_fast <<<"$(python3 - "$still" <<'PY'
import json, sys
still = int(sys.argv[1])
frames = json.load(open("auto.json"))["frames"]
n = [f["motion_blur_n"] for f in frames]
print(max(n[:still]), min(n[still + 1:]))
print("auto N per frame:", n, file=sys.stderr)
print("largest offset (px):", [round(f["largest_offset_px"], 1) for f in frames], file=sys.stderr)
PY
)"
echo "auto: $auto dB with $views views (still frames N <= $n_still, moving frames N >= $n_fast);" \
  "best fixed N = $best_n: $best dB with $best_views views"
awk -v t0="$t4" -v t1="$t5" -v t2="$t6" -v t3="$t7" -v f=$((frames - 1)) -v r=$((moving * m + 1)) 'BEGIN {
  printf "decoding %d frames with auto N: %.2f s; rendering the %d sub-frames: %.2f s\n", f, t1 - t0, r, t3 - t2 }'
[ "$n_still" -eq 1 ] || fail "auto picks N = $n_still for a still camera (want 1)"
[ "$n_fast" -ge 4 ] || fail "auto picks N = $n_fast for a moving camera (want >= 4)"
awk -v a="$auto" -v b="$best" 'BEGIN { exit !(a >= b - 0.5) }' ||
  fail "auto ($auto dB) is more than 0.5 dB below the best fixed N ($best dB)"
[ "$views" -lt "$best_views" ] || fail "auto uses $views views, not fewer than the best fixed N's $best_views"
echo "motion_blur_test: all checks passed"
