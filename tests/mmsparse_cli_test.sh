#!/usr/bin/env bash
# mmsparse (issue 18), the render-less loop in one command, on a small mmscene
# walk with the glossy spheres: it finishes, writes the stream and a report
# that renders fewer pixels than the full render; the stream decodes and its
# masked pixels are exactly the full render's; the same command again runs no
# step and touches no file; an interrupted run resumes at the first render job
# not done; an encode option changed redoes the encodes but no full render;
# bad options, a missing renderer and a failing step exit non-zero, naming why.
# Usage: mmsparse_cli_test.sh BIN_DIR WORK_DIR
set -euo pipefail
bin=$1
work=$2
rm -rf "$work" && mkdir -p "$work" && cd "$work"
fail() { echo "FAIL: $*" >&2; exit 1; }
py=/usr/bin/python3
[ -x "$py" ] || { echo "/usr/bin/python3 not installed: skipped"; exit 77; }
"$py" -c "import numpy, PIL" 2>/dev/null || { echo "numpy or PIL missing for $py: skipped"; exit 77; }
[ -x "$bin/mmsparse" ] || fail "$bin/mmsparse is not there or not executable"

scene=(--path walk --frames 17 --size 96x64 --supersample 2 --glossy)
run=("$bin/mmsparse" "${scene[@]}" --compare --exact -o walk.mmv)

# 1. The whole loop.
"${run[@]}" >run1.out 2>run1.err || fail "mmsparse failed: $(tail -20 run1.err)"
[ -s walk.mmv ] || fail "no stream"
cp walk.mmv first_run.mmv
w=walk.mmv.work
for n in 1 2 3 4 5 6 7 8; do
  grep -q "^\[$n/8\]" run1.err || fail "no progress line for step $n: $(cat run1.err)"
  [ -f "$w/step_$n.done" ] || fail "no stamp for step $n"
done
grep -q "rendering .* keyframes" run1.err || fail "step 3 does not say it renders keyframes"
grep -q "pixels rendered" run1.out || fail "no report on stdout: $(cat run1.out)"
"$py" - "$w" <<'PY' || fail "report: $(cat $w/report.json)"
import json, sys
r = json.load(open(sys.argv[1] + "/report.json"))
assert r["frames"] == 17 and r["width"] == 96 and r["height"] == 64, r
assert 2 <= r["frames_rendered_in_full"] < 17, r["keyframes"]
assert r["pixels_rendered"] < r["pixels_full_render"] == 17 * 96 * 64, r
assert r["missing_pixels"] > 0, "the glossy walk has no missing pixels"
assert r["render"]["by_pass"]["pixels"]["pixels"] == r["missing_pixels"]
assert r["render"]["total"]["rays"] < r["full_render"]["render"]["rays"], r["render"]
assert r["bytes"]["stream"] > 0 and r["bytes"]["sent_pixels"]["pixels"] == r["missing_pixels"], r["bytes"]
assert r["psnr"]["psnr_inbetweens"] is None or r["psnr"]["psnr_inbetweens"] > 25, r["psnr"]
assert r["full_render_mmenc"]["bytes"] > 0, r
PY

# 2. It decodes, and every pixel the masks name is the full render's.
"$bin/mmdec" walk.mmv -o dec -q || fail "mmdec does not decode the stream"
"$py" - "$w" <<'PY' || fail "masked pixels are not exact"
import glob, os, sys
import numpy as np
from PIL import Image
w = sys.argv[1]
masks = sorted(glob.glob(w + "/masks/frame_*.png"))
assert masks, "no masks"
checked = 0
for m in masks:
    f = int(os.path.basename(m)[6:11])
    mask = np.asarray(Image.open(m).convert("L")) == 255
    dec = np.asarray(Image.open("dec/%06d.png" % f).convert("RGB"))
    full = np.asarray(Image.open(w + "/full/images/frame_%05d.png" % f).convert("RGB"))
    bad = (dec != full).any(axis=2) & mask
    assert not bad.any(), "frame %d: %d of %d masked pixels differ" % (f, bad.sum(), mask.sum())
    checked += int(mask.sum())
assert checked > 0
print("masked pixels exact:", checked)
PY

# 3. The same command again: every step skipped, no file written.
find walk.mmv "$w" -type f -printf '%p %s %T@\n' | sort >before.txt
"${run[@]}" >run2.out 2>run2.err || fail "the second run failed: $(tail -20 run2.err)"
for n in 1 2 3 4 5 6 7 8; do
  grep -q "^\[$n/8\] .*skipped" run2.err || fail "step $n not skipped: $(cat run2.err)"
done
if grep -q "rendering\|encoding" run2.err; then fail "the second run did work: $(cat run2.err)"; fi
grep -q "nothing to do" run2.err || fail "the second run does not say it did nothing"
find walk.mmv "$w" -type f -printf '%p %s %T@\n' | sort >after.txt
diff before.txt after.txt >/dev/null || fail "the second run changed files: $(diff before.txt after.txt | head)"
cmp -s run1.out run2.out || fail "the second run's report differs"

# 4. An encode option changed: the encodes again, no render in full.
"$bin/mmsparse" "${scene[@]}" --compare --exact --no-full-encode --mmenc-args "--quality 90" -o walk.mmv >run3.out 2>run3.err ||
  fail "mmsparse with --mmenc-args failed: $(tail -20 run3.err)"
for n in 1 2 3 4; do grep -q "^\[$n/8\] .*skipped" run3.err || fail "step $n redone for an mmenc option"; done
grep -q "^\[5/8\] first encode: finding" run3.err || fail "step 5 not redone: $(cat run3.err)"
grep -q "^\[8/8\] report (full render): skipped" run3.err || fail "the full render redone: $(cat run3.err)"

# 4b. A user mask (view-dependent material): OR'ed in, rendered, sent, exact;
#     the user's files untouched.
"$py" - <<'PY'
import os
from PIL import Image, ImageDraw
os.makedirs("user", exist_ok=True)
m = Image.new("L", (96, 64), 0)
ImageDraw.Draw(m).rectangle([10, 10, 39, 29], fill=255)  # 30 x 20
m.save("user/frame_00003.png")
Image.new("L", (96, 64), 255).save("user/frame_00000.png")  # a keyframe: ignored
PY
md5sum user/* >user.md5
"$bin/mmsparse" "${scene[@]}" --compare --exact --no-full-encode --mmenc-args "--quality 90" --user-masks user -o walk.mmv \
  >run4.out 2>run4.err || fail "mmsparse --user-masks failed: $(tail -20 run4.err)"
md5sum -c --quiet user.md5 || fail "--user-masks files were changed"
grep -q "^\[3/8\] keyframes: skipped" run4.err || fail "--user-masks redid the keyframes: $(cat run4.err)"
"$bin/mmdec" walk.mmv -o dec_user -q || fail "mmdec does not decode the --user-masks stream"
"$py" - "$w" <<'PY' || fail "--user-masks: $(cat $w/masks/masks.json)"
import json, sys
import numpy as np
from PIL import Image
w = sys.argv[1]
s = json.load(open(w + "/masks/masks.json"))
e = [f for f in s["frames"] if f["frame"] == 3][0]
assert e["user"] == 600 and e["total"] >= 600 and e["total"] >= e["encoder_total"], e
mask = np.asarray(Image.open(w + "/masks/frame_00003.png").convert("L")) == 255
assert mask[10:30, 10:40].all() and mask.sum() == e["total"], mask.sum()
dec = np.asarray(Image.open("dec_user/000003.png").convert("RGB"))
full = np.asarray(Image.open(w + "/full/images/frame_00003.png").convert("RGB"))
assert (dec == full)[mask].all(), "masked pixels differ"
r = json.load(open(w + "/report.json"))
assert r["missing_pixels"] == s["missing_pixels"] == s["encoder_missing_pixels"] + sum(
    f["total"] - f["encoder_total"] for f in s["frames"] if "encoder_total" in f), (r["missing_pixels"], s)
PY

# 5. Interrupted, it resumes at the first render job not done (a slow
#    mmscene: each job of missing pixels sleeps; killed once the first is done).
mkdir slow
for t in mmenc mmdec mmplan; do [ -e "$bin/$t" ] && ln -s "$bin/$t" slow/$t; done
cat >slow/mmscene <<EOF
#!/bin/sh
case " \$* " in *" --depth-only "*) ;; *" --pixels "*) sleep 1 ;; esac
exec "$bin/mmscene" "\$@"
EOF
chmod +x slow/mmscene
slow_run=("$bin/mmsparse" "${scene[@]}" --exact --chunk 4 --bin slow -o cut.mmv)
"${slow_run[@]}" >cut1.out 2>cut1.err &
pid=$!
for _ in $(seq 300); do
  [ -f cut.mmv.work/pixels.parts/part_000.done ] && break
  sleep 0.05
done
[ -f cut.mmv.work/pixels.parts/part_000.done ] || { kill $pid 2>/dev/null || true; fail "no pixels job finished: $(cat cut1.err)"; }
kill -TERM $pid
status=0
wait $pid || status=$?
[ "$status" -ne 0 ] || fail "the interrupted run exited 0"
grep -q "interrupted" cut1.err || fail "the interrupted run does not say so: $(cat cut1.err)"
[ ! -e cut.mmv ] || fail "the interrupted run wrote the stream"
"${slow_run[@]}" >cut2.out 2>cut2.err || fail "the resumed run failed: $(tail -20 cut2.err)"
grep -q "^\[1/8\] depth pass: skipped" cut2.err || fail "the depth pass was redone: $(cat cut2.err)"
grep -q "^\[3/8\] keyframes: skipped" cut2.err || fail "the keyframes were rendered again: $(cat cut2.err)"
grep -q "^\[6/8\] pixels:   job 1/[0-9]* (frames [0-9,-]*): done before" cut2.err || fail "the first pixels job was redone: $(cat cut2.err)"
[ -s cut.mmv ] || fail "the resumed run wrote no stream"
cmp -s cut.mmv first_run.mmv || fail "the resumed run's stream differs from the uninterrupted one"

# 6. Errors exit non-zero and say why; inputs are never touched.
if "$bin/mmsparse" --no-such-option -o x.mmv 2>err.txt; then fail "an unknown option was accepted"; fi
grep -q "no-such-option" err.txt || fail "the unknown option is not named: $(cat err.txt)"
if "$bin/mmsparse" --renderer povray -o x.mmv 2>err.txt; then fail "--renderer povray accepted"; fi
grep -q -- "--renderer" err.txt || fail "a bad renderer is not explained: $(cat err.txt)"
mkdir empty
if "$bin/mmsparse" --bin empty -o x.mmv 2>err.txt; then fail "ran without mmscene"; fi
grep -q "mmscene is not at" err.txt || fail "a missing mmscene is not explained: $(cat err.txt)"
if "$bin/mmsparse" --renderer blender --blender /no/such/blender -o x.mmv 2>err.txt; then fail "ran without blender"; fi
grep -q "blender is not installed" err.txt || fail "a missing blender is not explained: $(cat err.txt)"
if "$bin/mmsparse" "${scene[@]}" --mmenc-args "--quality 500" -o bad.mmv >/dev/null 2>err.txt; then
  fail "a failing mmenc was not an error"
fi
grep -q "\[5/8\] first encode failed" err.txt || fail "the failing step is not named: $(cat err.txt)"
grep -q "command: .*mmenc" err.txt || fail "the failing command is not shown: $(cat err.txt)"
grep -q -- "--quality" err.txt || fail "mmenc's message is not shown: $(cat err.txt)"
[ ! -e bad.mmv ] || fail "a failed run left a stream"
echo "mmsparse_cli: OK"
