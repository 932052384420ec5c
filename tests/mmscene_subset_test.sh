#!/usr/bin/env bash
# mmscene --only-frames and --pixels (issue 18): transforms.json lists every
# frame; only the rendered ones have file_path/depth_file_path and files; the
# masked render is RGBA with alpha = the mask and prints rays = pixels x K^2.
# Usage: mmscene_subset_test.sh BIN_DIR WORK_DIR
set -euo pipefail
bin=$1
work=$2
rm -rf "$work" && mkdir -p "$work" && cd "$work"
fail() { echo "FAIL: $*" >&2; exit 1; }
command -v python3 >/dev/null || { echo "python3 not installed: skipped"; exit 77; }
command -v oiiotool >/dev/null || { echo "oiiotool not installed: skipped"; exit 77; }

"$bin/mmscene" --path orbit --frames 10 --size 64x40 --only-frames 0,3-5,9 -o sub >/dev/null
python3 - <<'PY' || fail "--only-frames: transforms.json"
import json, os
d = json.load(open("sub/transforms.json"))
f = d["frames"]
assert len(f) == 10, len(f)
rendered = [i for i, e in enumerate(f) if "file_path" in e]
assert rendered == [0, 3, 4, 5, 9], rendered
for i, e in enumerate(f):
    assert "transform_matrix" in e
    assert ("depth_file_path" in e) == (i in rendered)
    assert os.path.exists("sub/images/frame_%05d.png" % i) == (i in rendered)
    assert os.path.exists("sub/depth/frame_%05d.exr" % i) == (i in rendered)
PY
# Bad lists name the option and exit 2.
for bad in 10 1,x 5-2 "" 1,,2; do
  if "$bin/mmscene" --frames 10 --size 64x40 --only-frames "$bad" -o bad 2>err.txt >/dev/null; then
    fail "--only-frames '$bad' accepted"
  fi
  grep -q -- "--only-frames" err.txt || fail "the error for '$bad' does not name --only-frames: $(cat err.txt)"
done

# --pixels: a mask for frame 2 only (a 20x10 block = 200 pixels), K = 3.
mkdir masks
oiiotool --pattern constant:color=0 64x40 1 --box:color=1:fill=1 10,10,29,19 -d uint8 -o masks/frame_00002.png
"$bin/mmscene" --path orbit --frames 4 --size 64x40 --supersample 3 --pixels masks -o px > px.txt
grep -q "frame 2: 200 pixels, 1800 rays" px.txt || fail "--pixels: rays per frame: $(cat px.txt)"
grep -q "rendered 1 of 4 frames, 1800 rays cast in total" px.txt || fail "--pixels: total: $(cat px.txt)"
[ "$(ls px/images)" = frame_00002.png ] || fail "--pixels rendered frames without a mask"
oiiotool --info px/images/frame_00002.png | grep -q "4 channel" || fail "--pixels wrote no alpha"
oiiotool px/images/frame_00002.png --ch A masks/frame_00002.png --diff >d.txt 2>&1 || fail "alpha is not the mask: $(cat d.txt)"
# The masked pixels are those of the full render.
"$bin/mmscene" --path orbit --frames 4 --size 64x40 --supersample 3 -o full >/dev/null
oiiotool full/images/frame_00002.png --cut 20x10+10+10 -o a.png
oiiotool px/images/frame_00002.png --ch R,G,B --cut 20x10+10+10 -o b.png
oiiotool a.png b.png --diff >d2.txt 2>&1 || fail "masked pixels differ from the full render: $(cat d2.txt)"
# A mask of the wrong size is an error naming it.
oiiotool --pattern constant:color=1 32x20 1 -d uint8 -o masks/frame_00001.png
if "$bin/mmscene" --path orbit --frames 4 --size 64x40 --pixels masks -o px2 2>err.txt >/dev/null; then
  fail "a 32x20 mask for 64x40 frames was accepted"
fi
grep -q "frame_00001.png" err.txt || fail "the size error does not name the mask: $(cat err.txt)"
echo "mmscene_subset: OK"
