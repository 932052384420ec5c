#!/usr/bin/env bash
# mmplay's walkthrough (--walk) on a virtual X server: keys sent with xdotool
# move the free camera to three positions (the start, 3x D, then 2x W), the
# window is captured with ImageMagick's import after each, and its pixels are
# compared with the library's view at the same camera, computed
# independently: the test applies the same moves to frame 0's matrix
# (python3, the same double arithmetic as mmplay: centre + step * axis) and
# has `mmdec --camera` synthesise those cameras. mmplay puts the picture on
# screen unscaled and unchanged, so they must be equal pixel for pixel.
# Exits 77 (skipped) when Xvfb, xdotool or mmplay (SDL2) is missing.
# Usage: mmplay_walk_test.sh BIN_DIR WORK_DIR
set -euo pipefail
bin=$1
work=$2
rm -rf "$work" && mkdir -p "$work" && cd "$work"
fail() { echo "FAIL: $*" >&2; exit 1; }
limit=60  # seconds any one wait may take before the test fails
step=0.1

[ -x "$bin/mmplay" ] || { echo "mmplay was not built (SDL2 missing): skipped" >&2; exit 77; }
for tool in Xvfb xdotool; do
  command -v "$tool" > /dev/null || { echo "$tool is not installed: skipped" >&2; exit 77; }
done
for tool in import ffmpeg python3; do
  command -v "$tool" > /dev/null || fail "$tool is not installed (scripts/install-deps)"
done

"$bin/mmplay" --help > help.txt || fail "--help failed"
for opt in --walk --cameras --step --turn --threads; do
  grep -q -- "$opt" help.txt || fail "--help does not mention $opt"
done

"$bin/mmscene" --path orbit --frames 9 --size 96x64 -o scene > /dev/null
"$bin/mmenc" scene/transforms.json -o s.mmv --keyint 4 --lossless -q

echo '{"fl_x": 50, "w": 32, "h": 32, "frames": [{"transform_matrix": [[1,0,0,0],[0,1,0,0],[0,0,1,0],[0,0,0,1]]}]}' \
  > wrong_size.json
if "$bin/mmplay" s.mmv --walk --cameras wrong_size.json 2> err.txt; then fail "a camera file of another size accepted"; fi
grep -q "wrong_size.json: .*32x32" err.txt || fail "the size mismatch is not reported: $(cat err.txt)"

# The three cameras: frame 0's, then 3 steps right (+x of the camera), then
# 2 steps forward (-z), each component as centre + step * axis.
python3 - "$step" << 'PY'
import json, sys
step = float(sys.argv[1])
doc = json.load(open("scene/transforms.json"))
m = [list(r) for r in doc["frames"][0]["transform_matrix"]]
def moved(m, col, sign, n):
    m = [list(r) for r in m]
    for _ in range(n):
        axis = [sign * m[i][col] for i in range(3)]
        for i in range(3):
            m[i][3] = m[i][3] + step * axis[i]
    return m
right = moved(m, 0, 1.0, 3)
forward = moved(right, 2, -1.0, 2)
out = {k: doc[k] for k in ("fl_x", "fl_y", "cx", "cy", "w", "h") if k in doc}
out["frames"] = [{"transform_matrix": x} for x in (m, right, forward)]
json.dump(out, open("cams.json", "w"), indent=1)
PY
"$bin/mmdec" s.mmv --camera cams.json -o views 2> views.log || fail "mmdec --camera failed: $(cat views.log)"
[ "$(ls views | wc -l)" = 3 ] || fail "mmdec --camera wrote $(ls views | wc -l) views, not 3"

Xvfb -displayfd 3 -screen 0 640x480x24 -nolisten tcp 3> display.txt 2> xvfb.log &
xvfb_pid=$!
player_pid=
cleanup() {
  [ -z "$player_pid" ] || kill "$player_pid" 2> /dev/null || true
  kill "$xvfb_pid" 2> /dev/null || true
  wait 2> /dev/null || true
}
trap cleanup EXIT
deadline=$((SECONDS + limit))
while ((SECONDS < deadline)); do
  [ -s display.txt ] && break
  kill -0 "$xvfb_pid" 2> /dev/null || fail "Xvfb did not start: $(cat xvfb.log)"
  sleep 0.1
done
[ -s display.txt ] || fail "Xvfb did not report its display"
export DISPLAY=:$(head -1 display.txt)
export SDL_VIDEODRIVER=x11  # on screen or an error: never the silent fallback to memory

# same_picture SHOT.rgb EXPECTED.png: the 96x64 capture is the picture.
same_picture() {
  ffmpeg -v error -y -i "$2" -f rawvideo -pix_fmt rgb24 expected.rgb
  python3 - "$1" expected.rgb << 'PY' || fail "the window does not show $2"
import sys
shot, expected = open(sys.argv[1], "rb").read(), open(sys.argv[2], "rb").read()
if len(shot) != len(expected) or len(shot) != 96 * 64 * 3:
    sys.exit(f"sizes: capture {len(shot)} bytes, view {len(expected)} bytes, expected {96 * 64 * 3}")
bad = [i // 3 for i in range(0, len(shot), 3) if shot[i:i + 3] != expected[i:i + 3]]
if bad:
    x, y = bad[0] % 96, bad[0] // 96
    sys.exit(f"{len(bad)} of {96 * 64} pixels differ, the first at ({x}, {y})")
PY
}

"$bin/mmplay" s.mmv --walk --cameras scene/transforms.json --step "$step" > player.log 2>&1 &
player_pid=$!
wid=
deadline=$((SECONDS + limit))
while ((SECONDS < deadline)); do
  wid=$(xdotool search --onlyvisible --name '^mmplay' 2> /dev/null | head -1) || true
  [ -n "$wid" ] && break
  kill -0 "$player_pid" 2> /dev/null || fail "mmplay exited: $(cat player.log)"
  sleep 0.1
done
[ -n "$wid" ] || fail "no mmplay window appeared"
title() { xdotool getwindowname "$wid"; }
wait_title() {  # REGEX: the title (set once the picture is on screen) matches
  local t deadline=$((SECONDS + limit))
  while ((SECONDS < deadline)); do
    t=$(title)
    [[ $t =~ $1 ]] && return 0
    kill -0 "$player_pid" 2> /dev/null || fail "mmplay exited: $(cat player.log)"
    sleep 0.1
  done
  fail "the title never matched '$1'; it is '$t'"
}
capture() { import -window "$wid" -depth 8 "rgb:$1"; }
place='face [0-9]+ t [0-9.]+ t2 [0-9.]+ - distance [-0-9.e+]+ - [0-9.]+ ms \(budget 33.3 ms'

wait_title "walk #0 - .*$place"
echo "start: $(title)"
capture shot.rgb
same_picture shot.rgb views/view_00000.png
xdotool windowfocus --sync "$wid" key d d d
wait_title "walk #3 - .*$place"
echo "3x D: $(title)"
capture shot.rgb
same_picture shot.rgb views/view_00001.png
xdotool windowfocus --sync "$wid" key w w
wait_title "walk #5 - .*$place"
echo "2x W: $(title)"
capture shot.rgb
same_picture shot.rgb views/view_00002.png
cmp -s views/view_00000.png views/view_00001.png && fail "the moves did not change the view"

# A drag turns (the move count goes on), home goes back to the start.
xdotool mousemove --window "$wid" 40 30 mousedown 1 mousemove --window "$wid" 50 30 mouseup 1
wait_title "walk #([6-9]|[1-9][0-9]+) - "
xdotool windowfocus --sync "$wid" key Home
sleep 0.5
wait_title "walk #[0-9]+ - .*$place"
capture shot.rgb
same_picture shot.rgb views/view_00000.png

xdotool windowfocus --sync "$wid" key Escape
deadline=$((SECONDS + limit))
while ((SECONDS < deadline)); do
  kill -0 "$player_pid" 2> /dev/null || break
  sleep 0.1
done
status=0
wait "$player_pid" || status=$?
player_pid=
[ "$status" -eq 0 ] || fail "mmplay exited with status $status after escape: $(cat player.log)"
echo "mmplay_walk_test: three walkthrough positions shown exactly as mmdec --camera synthesises them"
