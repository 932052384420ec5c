#!/usr/bin/env bash
# gst_test.sh PLUGIN_DIR SEEK_CHECK CONFORMANCE_DIR WORK_DIR
# The mmv GStreamer plugin: every conformance stream decoded by
#   filesrc ! mmvdemux ! mmvdec ! filesink
# matches its MD5s (RGB rows carry GStreamer's padding to 4 bytes, stripped
# here; alpha_* streams come out RGBA), the same through a queue (push mode),
# the README's pipeline and playbin run headless, and seeking lands on the
# right frames (mmv_gst_seek_check). Exits 77 without gst-launch-1.0.
set -euo pipefail
plugin_dir=$1 seek_check=$2 conf=$3 work=$4
command -v gst-launch-1.0 >/dev/null && command -v gst-inspect-1.0 >/dev/null || {
  echo "gst-launch-1.0 not found: skipped"; exit 77; }
rm -rf "$work" && mkdir -p "$work"
export GST_PLUGIN_PATH=$plugin_dir GST_REGISTRY=$work/registry.bin GST_REGISTRY_FORK=no
gst-inspect-1.0 mmvdemux >/dev/null
gst-inspect-1.0 mmvdec >/dev/null

# Decode every stream, in pull mode and (through a queue) in push mode.
: >"$work/list"
n=0
for s in "$conf"/streams/*.mmv; do
  name=$(basename "$s" .mmv)
  fmt=RGB bpp=3
  case $name in alpha_*) fmt=RGBA bpp=4 ;; esac
  # width and height from the caps mmvdec negotiates
  caps=$(gst-launch-1.0 -v filesrc location="$s" ! mmvdemux ! mmvdec ! fakesink num-buffers=1 2>/dev/null |
    grep -o 'video/x-raw, format=(string)[A-Z]*, width=(int)[0-9]*, height=(int)[0-9]*' | head -1)
  w=$(sed 's/.*width=(int)\([0-9]*\).*/\1/' <<<"$caps") h=$(sed 's/.*height=(int)\([0-9]*\).*/\1/' <<<"$caps")
  for mode in pull push; do
    q=""; [ $mode = push ] && q="queue !"
    gst-launch-1.0 -q filesrc location="$s" ! $q mmvdemux ! mmvdec ! "video/x-raw,format=$fmt" ! \
      filesink location="$work/$name.$mode.raw"
    echo "$work/$name.$mode.raw $w $h $bpp $conf/md5/$name.md5 $name($mode,${w}x${h},$fmt)" >>"$work/list"
  done
  n=$((n + 1))
done

# Strip the row padding, MD5 each frame, compare with the .md5 files exactly.
fail=0
python3 - "$work/list" <<'PY' || fail=1
import hashlib, sys
bad = 0
for line in open(sys.argv[1]):
    path, w, h, bpp, md5file, label = line.split()
    w, h, bpp = int(w), int(h), int(bpp)
    row = w * bpp
    stride = (row + 3) // 4 * 4  # GstVideoInfo's default stride for packed RGB/RGBA
    data = open(path, "rb").read()
    size = stride * h
    got = "".join(
        f"{hashlib.md5(b''.join(data[i + y * stride:i + y * stride + row] for y in range(h))).hexdigest()}  {i // size}\n"
        for i in range(0, len(data), size))
    ok = len(data) % size == 0 and got == open(md5file).read()
    bad += not ok
    print(("ok   " if ok else "FAIL ") + f"{label}: {got.count(chr(10))} frames")
sys.exit(1 if bad else 0)
PY

s=$conf/streams/av1_orbit_quadratic.mmv
gst-launch-1.0 -q filesrc location="$s" ! mmvdemux ! mmvdec ! videoconvert ! fakesink
echo "ok   filesrc ! mmvdemux ! mmvdec ! videoconvert ! fakesink"
gst-launch-1.0 -q playbin uri="file://$(realpath "$s")" video-sink=fakesink audio-sink=fakesink
echo "ok   playbin (typefinding .mmv)"
"$seek_check" "$s" "$conf/md5/av1_orbit_quadratic.md5" 5 16 0 9 || fail=1
"$seek_check" "$conf/streams/projective_nearest_odd.mmv" "$conf/md5/projective_nearest_odd.md5" 7 3 || fail=1
rm -f "$work"/*.raw
[ $fail = 0 ] && echo "gstreamer: $n streams match their MD5s, seeking ok"
exit $fail
