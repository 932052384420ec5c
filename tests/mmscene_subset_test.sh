#!/usr/bin/env bash
# mmscene --only-frames, --pixels and --depth-only (issue 18): transforms.json
# lists every frame; only the rendered ones have file_path/depth_file_path and
# files; the masked render is RGBA with alpha = the mask and prints rays =
# pixels x K^2; the depth pass writes only depth (the full render's, exactly)
# at one ray per pixel; every run writes render_log.json.
# Usage: mmscene_subset_test.sh BIN_DIR WORK_DIR
set -euo pipefail
bin=$1
work=$2
rm -rf "$work" && mkdir -p "$work" && cd "$work"
fail() { echo "FAIL: $*" >&2; exit 1; }
command -v python3 >/dev/null || { echo "python3 not installed: skipped"; exit 77; }
command -v oiiotool >/dev/null || { echo "oiiotool not installed: skipped"; exit 77; }
command -v idiff >/dev/null || { echo "idiff not installed: skipped"; exit 77; }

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

# --depth-only: depth for the listed frames only, no images, one ray per pixel.
"$bin/mmscene" --path orbit --frames 10 --size 64x40 --supersample 3 --glossy --depth-only --only-frames 3-5 \
  -o dep > dep.txt
grep -q "frame 4: 2560 pixels, 2560 rays" dep.txt || fail "--depth-only: rays per frame: $(cat dep.txt)"
grep -q "rendered 3 of 10 frames, 7680 rays cast in total" dep.txt || fail "--depth-only: total: $(cat dep.txt)"
[ ! -e dep/images ] || [ -z "$(ls dep/images)" ] || fail "--depth-only wrote images: $(ls dep/images)"
python3 - <<'PY' || fail "--depth-only: transforms.json or render_log.json"
import json, os
d = json.load(open("dep/transforms.json"))
f = d["frames"]
assert len(f) == 10, len(f)
assert all("file_path" not in e for e in f)
assert [i for i, e in enumerate(f) if "depth_file_path" in e] == [3, 4, 5]
assert sorted(os.listdir("dep/depth")) == ["frame_%05d.exr" % i for i in (3, 4, 5)]
assert d["mm_scene"]["depth_only"] is True and "pixels" not in d["mm_scene"]
log = json.load(open("dep/render_log.json"))
assert [(e["frame"], e["pass"], e["pixels"], e["rays"]) for e in log["frames"]] == \
    [(i, "depth", 2560, 2560) for i in (3, 4, 5)], log["frames"]
assert log["totals"]["rays"] == 7680 and log["totals"]["by_pass"]["depth"]["frames"] == 3
assert all(e["seconds"] >= 0 for e in log["frames"])
PY
# Its depth is the full render's (sub: supersample 1, no --glossy), exactly
# (the files differ only in their DateTime).
for i in 3 4 5; do
  n=$(printf frame_%05d.exr "$i")
  idiff -fail 0 -warn 0 "sub/depth/$n" "dep/depth/$n" >d3.txt 2>&1 || fail "depth-only $n differs: $(cat d3.txt)"
  oiiotool --dumpdata "sub/depth/$n" | tail -n +2 >a.txt
  oiiotool --dumpdata "dep/depth/$n" | tail -n +2 >b.txt
  { [ -s a.txt ] && cmp -s a.txt b.txt; } || fail "depth-only $n: values differ"
done
# Into the keyframe pass's directory: deletes nothing; the log keeps both passes.
"$bin/mmscene" --path orbit --frames 10 --size 64x40 --depth-only -o sub >/dev/null
python3 - <<'PY' || fail "--depth-only into a keyframe directory"
import json, os
for i in (0, 3, 4, 5, 9):
    assert os.path.exists("sub/images/frame_%05d.png" % i), i
f = json.load(open("sub/transforms.json"))["frames"]
assert all("file_path" not in e and "depth_file_path" in e for e in f)
log = json.load(open("sub/render_log.json"))
passes = [(e["frame"], e["pass"]) for e in log["frames"]]
assert passes == sorted([(i, "full") for i in (0, 3, 4, 5, 9)] + [(i, "depth") for i in range(10)]), passes
t = log["totals"]
assert t["frames"] == 15 and t["by_pass"]["full"]["rays"] == 5 * 2560 and t["by_pass"]["depth"]["rays"] == 25600
PY
# The masked run's log: pass "pixels", its masked pixel count.
python3 - <<'PY' || fail "--pixels: render_log.json"
import json
log = json.load(open("px/render_log.json"))
assert [(e["frame"], e["pass"], e["pixels"], e["rays"]) for e in log["frames"]] == [(2, "pixels", 200, 1800)]
PY
# --depth-only does not combine with --pixels or --sprite: exit 2, naming both.
for extra in "--pixels masks" --sprite; do
  rc=0
  # shellcheck disable=SC2086
  "$bin/mmscene" --path orbit --frames 4 --size 64x40 --depth-only $extra -o bad2 2>err.txt >/dev/null || rc=$?
  [ $rc -eq 2 ] || fail "--depth-only $extra: exit $rc, not 2"
  grep -q -- "--depth-only and ${extra%% *}" err.txt || fail "--depth-only $extra: $(cat err.txt)"
done
[ ! -e bad2 ] || fail "a rejected --depth-only run created its directory"
echo "mmscene_subset: OK"
