#!/usr/bin/env bash
# Views of any camera from the command line (docs/api.md): mmdec --camera
# CAMS.json writes the view of every camera of a transforms.json-style file
# (pose and intrinsics, no images), mmscene --cameras renders exactly those
# cameras, so a free view can be checked against the truth. A node's camera
# must give the node's decode, an in-between's camera its frame's within the
# stated tolerance, a camera between frames and one off the path a view close
# to the render there; a file without sizes is refused.
# Usage: camera_cli_test.sh BIN_DIR WORK_DIR
set -euo pipefail
bin=$1
work=$2
rm -rf "$work" && mkdir -p "$work" && cd "$work"
fail() { echo "FAIL: $*" >&2; exit 1; }
command -v oiiotool >/dev/null || { echo "oiiotool not installed: skipped"; exit 77; }

"$bin/mmscene" --path orbit --frames 9 --size 96x64 -o scene >/dev/null
"$bin/mmenc" scene/transforms.json -o s.mmv --keyint 4 --lossless -q
# The scene's cameras without their images: frames 0 (a node), 2 (an
# in-between), a camera halfway between frames 5 and 6 (frame 5's
# orientation), and frame 3 moved off
# the path by 0.3 up.
python3 - <<'PY'
import json
doc = json.load(open("scene/transforms.json"))
f = doc["frames"]
def cam(m): return {"transform_matrix": m}
mid = [list(r) for r in f[5]["transform_matrix"]]  # frame 5's orientation, halfway to frame 6's centre
for r in range(3):
    mid[r][3] = (f[5]["transform_matrix"][r][3] + f[6]["transform_matrix"][r][3]) / 2
off = [list(r) for r in f[3]["transform_matrix"]]
off[1][3] += 0.3
out = {k: doc[k] for k in ("fl_x", "fl_y", "cx", "cy", "w", "h")}
out["frames"] = [cam(f[0]["transform_matrix"]), cam(f[2]["transform_matrix"]), cam(mid), cam(off)]
json.dump(out, open("cams.json", "w"), indent=1)
PY
"$bin/mmdec" s.mmv --camera cams.json -o views --md5 > views.md5 2> views.log
[ "$(ls views | wc -l)" = 4 ] || fail "mmdec --camera wrote $(ls views | wc -l) views, not 4"
"$bin/mmdec" s.mmv --md5 > frames.md5
[ "$(sed -n 1p views.md5 | cut -d' ' -f1)" = "$(sed -n 1p frames.md5 | cut -d' ' -f1)" ] ||
  fail "the view at node 0's camera is not frame 0"
grep -q "camera 3: face 0 at t" views.log || fail "the camera off the path was not served from face 0: $(cat views.log)"
"$bin/mmscene" --cameras cams.json -o truth >/dev/null
[ -f truth/images/frame_00003.png ] || fail "mmscene --cameras rendered no fourth camera"
"$bin/mmdec" s.mmv --frames 2:2 -o dec >/dev/null
# oiiotool --diff exits non-zero when the images differ at all: its PSNR line is what counts.
psnr() { { oiiotool "$1" "$2" --diff 2>&1 || true; } | sed -n 's/.*Peak SNR = \([0-9.]*\).*/\1/p' | head -1; }
# The views between and off the frames must be as close to the renders at
# their cameras as the coded in-betweens are to theirs, within 1 dB.
# Measured here: frame 2's view 51.6 dB from frame 2; the in-betweens 20.67
# dB from their renders (96x64, aliased); the free views 20.4-20.6 dB.
inbetween=$("$bin/mmdec" s.mmv --psnr scene/transforms.json 2>&1 | sed -n 's/.*in-betweens \([0-9.]*\) dB.*/\1/p')
[ -n "$inbetween" ] || fail "no in-between PSNR from mmdec --psnr"
p=$(psnr views/view_00001.png dec/000002.png)
awk -v p="$p" 'BEGIN { exit !(p >= 40) }' || fail "the view at frame 2's camera is $p dB from frame 2 (>= 40)"
for i in 2 3; do
  p=$(psnr views/view_0000$i.png truth/images/frame_0000$i.png)
  awk -v p="$p" -v q="$inbetween" 'BEGIN { exit !(p >= q - 1) }' ||
    fail "view $i is $p dB from the render at its camera, the in-betweens $inbetween dB from theirs"
  echo "view $i against the render at its camera: $p dB (in-betweens: $inbetween dB)"
done
python3 -c "import json; d = json.load(open('cams.json')); del d['w']; json.dump(d, open('nosize.json', 'w'))"
if "$bin/mmdec" s.mmv --camera nosize.json -o bad 2> bad.log; then fail "a camera file without w, h was accepted"; fi
grep -q 'nosize.json' bad.log || fail "the error does not name the file: $(cat bad.log)"
echo "camera_cli: ok"
