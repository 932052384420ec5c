#!/usr/bin/env bash
# mmplay on a virtual X server (Xvfb): keys and a mouse drag sent with
# xdotool, the window captured with ImageMagick's import (a real X
# screenshot), and its pixels compared with the frame or view mmdec decodes
# (exactly: mmplay puts the decoded RGB on screen unchanged, each pixel
# --scale x --scale times). Also its errors, --help, playback to the end, and
# --screenshot. Exits 77 (skipped) only when Xvfb is not installed.
# Nothing here depends on speed: every wait polls for what it waits for, up
# to a generous limit (a loaded machine, a build beside the test), and
# playback is checked by frames that advance, not by how fast.
# Usage: mmplay_test.sh BIN_DIR WORK_DIR SOURCE_DIR
set -euo pipefail
bin=$1
work=$2
src=$3
rm -rf "$work" && mkdir -p "$work" && cd "$work"
fail() { echo "FAIL: $*" >&2; exit 1; }
limit=60  # seconds any one wait may take before the test fails
orbit=$src/conformance/streams/av1_orbit_quadratic.mmv  # 96x64, 17 frames: keyframes 0 and 16
slide=$src/conformance/streams/lossless_slide_linear.mmv  # 96x64, 9 frames

[ -x "$bin/mmplay" ] || fail "$bin/mmplay was not built (it needs SDL2: scripts/install-deps installs libsdl2-dev)"

# Without a display: --help, and errors that name the file.
"$bin/mmplay" --help > help.txt || fail "--help failed"
for opt in --loop --fps --start --frame --view --scale --screenshot; do
  grep -q -- "$opt" help.txt || fail "--help does not mention $opt"
done
if "$bin/mmplay" missing.mmv 2> err.txt; then fail "mmplay accepted a missing file"; fi
grep -q "missing.mmv" err.txt || fail "the error does not name the file: $(cat err.txt)"
head -c 300 "$orbit" > cut.mmv
if "$bin/mmplay" cut.mmv 2> err.txt; then fail "mmplay accepted a truncated stream"; fi
grep -q "cut.mmv: .*truncated" err.txt || fail "truncation not reported with the file: $(cat err.txt)"
if "$bin/mmplay" "$orbit" --frame 17 2> err.txt; then fail "--frame past the end accepted"; fi
if "$bin/mmplay" "$orbit" --view 9:0.5 2> err.txt; then fail "--view of a missing face accepted"; fi
grep -q "face 9" err.txt || fail "a missing face not named: $(cat err.txt)"

if ! command -v Xvfb > /dev/null; then
  echo "Xvfb is not installed (scripts/install-deps installs xvfb): skipping the on-screen checks" >&2
  exit 77
fi
for tool in xdotool import ffmpeg python3; do
  command -v "$tool" > /dev/null || fail "$tool is not installed (scripts/install-deps)"
done

# A server on a free display (-displayfd: the server picks it and says which).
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

# The reference pictures: every frame as PNG, then raw RGB.
"$bin/mmdec" "$orbit" -o orbit_frames -q
"$bin/mmdec" "$slide" -o slide_frames -q
rgb_of() { ffmpeg -v error -y -i "$1" -f rawvideo -pix_fmt rgb24 "$2"; }

# same_picture SHOT.rgb WIDTH HEIGHT SCALE EXPECTED.png: the capture is the
# expected picture with each pixel repeated SCALE x SCALE times.
same_picture() {
  rgb_of "$5" expected.rgb
  python3 - "$1" "$2" "$3" "$4" expected.rgb << 'EOF' || fail "the window does not show $5"
import sys
shot_path, w, h, s, expected_path = sys.argv[1], int(sys.argv[2]), int(sys.argv[3]), int(sys.argv[4]), sys.argv[5]
shot, expected = open(shot_path, "rb").read(), open(expected_path, "rb").read()
if len(expected) != w * h * 3 or len(shot) != w * s * h * s * 3:
    sys.exit(f"sizes: capture {len(shot)} bytes, expected {w * s}x{h * s}x3 from a {len(expected)}-byte frame")
bad = 0
for y in range(h * s):
    for x in range(w * s):
        a = shot[(y * w * s + x) * 3:][:3]
        b = expected[((y // s) * w + x // s) * 3:][:3]
        if a != b:
            if bad == 0:
                print(f"first difference at ({x}, {y}): {tuple(a)} on screen, {tuple(b)} decoded", file=sys.stderr)
            bad += 1
if bad:
    sys.exit(f"{bad} of {w * s * h * s} pixels differ")
EOF
}

start_player() {  # args...: starts mmplay, waits for its window
  "$bin/mmplay" "$@" > player.log 2>&1 &
  player_pid=$!
  wid=
  local deadline=$((SECONDS + limit))
  while ((SECONDS < deadline)); do
    wid=$(xdotool search --onlyvisible --name '^mmplay' 2> /dev/null | head -1) || true
    [ -n "$wid" ] && break
    kill -0 "$player_pid" 2> /dev/null || fail "mmplay $* exited: $(cat player.log)"
    sleep 0.1
  done
  [ -n "$wid" ] || fail "no mmplay window appeared"
}
title() { xdotool getwindowname "$wid"; }
wait_title() {  # REGEX: the title (set once the picture is on screen) matches
  local t deadline=$((SECONDS + limit))
  while ((SECONDS < deadline)); do
    t=$(title)
    [[ $t =~ $1 ]] && return 0
    sleep 0.1
  done
  fail "the title never matched '$1'; it is '$t'"
}
capture() { import -window "$wid" -depth 8 "rgb:$1"; }
stop_player() {
  xdotool windowfocus --sync "$wid" key q
  local deadline=$((SECONDS + limit))
  while ((SECONDS < deadline)); do
    kill -0 "$player_pid" 2> /dev/null || break
    sleep 0.1
  done
  local status=0
  wait "$player_pid" || status=$?
  player_pid=
  [ "$status" -eq 0 ] || fail "mmplay exited with status $status after q: $(cat player.log)"
}

# 1. Keys: from frame 0, right three times: frame 3 (an in-between), then end
# (keyframe 16).
start_player "$orbit" --frame 0 --scale 1
wait_title "frame 0 of 17 .*paused"
xdotool windowfocus --sync "$wid" key Right Right Right
wait_title "frame 3 of 17"
capture shot.rgb
same_picture shot.rgb 96 64 1 orbit_frames/000003.png
xdotool windowfocus --sync "$wid" key End
wait_title "frame 16 of 17"
capture shot.rgb
same_picture shot.rgb 96 64 1 orbit_frames/000016.png
stop_player
echo "mmplay_test: keys step to frames 3 and 16, shown exactly"

# 2. A mouse drag at --scale 2 (192 pixels span the 8 frame steps): from frame
# 2, 31 pixels right is position 2 + 31/24, between coded frames 3 and 4: a
# view synthesised from their face, which the title names.
start_player "$slide" --frame 2 --scale 2
wait_title "frame 2 of 9"
xdotool mousemove --window "$wid" 20 30 mousedown 1 mousemove --window "$wid" 51 30 mouseup 1
wait_title "view [0-9]+:[0-9]+/65536"
[[ $(title) =~ view\ ([0-9]+):([0-9]+)/65536 ]]
face=${BASH_REMATCH[1]}
t=${BASH_REMATCH[2]}
capture shot.rgb
"$bin/mmdec" "$slide" --face "$face" --t "$(python3 -c "print(repr($t / 65536))")" -o view.png -q
same_picture shot.rgb 96 64 2 view.png
# From there, right: the next coded frame.
xdotool windowfocus --sync "$wid" key Right
wait_title "frame 4 of 9"
capture shot.rgb
same_picture shot.rgb 96 64 2 slide_frames/000004.png
stop_player
echo "mmplay_test: a drag shows face $face at t $t/65536 exactly as mmdec synthesises it"

# 3. Playback: to the end and out (--autoexit), and looping (the title moves on).
# Looping is checked by progress: the title's frame number must move on by
# at least 5 frames (counted modulo the 17 frames, so wrapping around counts)
# within the limit, however slowly the machine plays.
timeout $((2 * limit)) "$bin/mmplay" "$orbit" --fps 100 --autoexit || fail "playing to the end failed"
start_player "$orbit" --loop --fps 20
frame_shown() {  # the frame number in the title, or nothing between frames
  [[ $(title) =~ ^mmplay.*frame\ ([0-9]+)\ of\ 17 ]] && echo "${BASH_REMATCH[1]}"
  return 0
}
advanced=0
last=
deadline=$((SECONDS + limit))
while ((advanced < 5 && SECONDS < deadline)); do
  kill -0 "$player_pid" 2> /dev/null || fail "mmplay --loop stopped: $(cat player.log)"
  now=$(frame_shown)
  if [ -n "$now" ]; then
    [ -z "$last" ] || advanced=$((advanced + (now - last + 17) % 17))
    last=$now
  fi
  sleep 0.05
done
((advanced >= 5)) || fail "in ${limit} s of looped playback the frame advanced by $advanced (title: '$(title)')"
kill -0 "$player_pid" || fail "mmplay --loop stopped"
stop_player
echo "mmplay_test: plays to the end and loops"

# 4. --screenshot of a --view: the window's contents as PPM.
"$bin/mmplay" "$orbit" --view 0:0.3 --scale 3 --screenshot view.ppm
"$bin/mmdec" "$orbit" --face 0 --t 0.3 -o view03.png -q
[ "$(head -c 15 view.ppm | tr '\n' ' ')" = "P6 288 192 255 " ] || fail "view.ppm is not a 288x192 PPM"
tail -c $((288 * 192 * 3)) view.ppm > view.rgb
same_picture view.rgb 96 64 3 view03.png
echo "mmplay_test: all checks passed"
