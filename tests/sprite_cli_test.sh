#!/usr/bin/env bash
# Sprites through the command-line tools (paper 4.4): mmscene --sprite renders
# the object alone as RGBA PNGs, mmenc --alpha encodes it with its alpha,
# mmdec writes RGBA PNGs, hashes R, G, B, A, and composites over a background
# (--background) exactly as oiiotool's "over" composites the render itself at
# the keyframes (lossless). Usage: sprite_cli_test.sh BIN_DIR WORK_DIR
set -euo pipefail
bin=$1
work=$2
rm -rf "$work" && mkdir -p "$work" && cd "$work"
fail() { echo "FAIL: $*" >&2; exit 1; }
command -v oiiotool >/dev/null || { echo "oiiotool not installed: skipped"; exit 77; }

"$bin/mmscene" --sprite --path orbit --frames 9 --size 96x64 -o sprite >/dev/null
oiiotool --info sprite/images/frame_00000.png | grep -q "4 channel" || fail "mmscene --sprite wrote no alpha"
grep -q '"sprite": true' sprite/transforms.json || fail "transforms.json does not say sprite"
version() { echo "$(od -An -tu1 -j8 -N1 "$1" | tr -d ' ').$(od -An -tu1 -j9 -N1 "$1" | tr -d ' ')"; }
"$bin/mmenc" sprite/transforms.json --alpha -o sprite.mmv --keyint 4 --lossless -q
[ "$(version sprite.mmv)" = 2.1 ] || fail "a sprite with node geometry and coded frame params must say version 2.1"
"$bin/mmenc" sprite/transforms.json --alpha --motion trajectory -o sprite1.mmv --keyint 4 --lossless -q
[ "$(version sprite1.mmv)" = 1.2 ] || fail "a sprite without node geometry must say version 1.2"

# Without --alpha and without node geometry the same input is an ordinary 1.0 stream.
"$bin/mmenc" sprite/transforms.json --motion auto -o plain.mmv --keyint 4 --lossless -q
[ "$(version plain.mmv)" = 1.0 ] || fail "a stream without alpha or geometry must say version 1.0"

# RGBA PNGs, MD5s of R, G, B, A (stable), checked by --verify.
"$bin/mmdec" sprite.mmv -o frames -q
[ "$(ls frames | wc -l)" -eq 9 ] || fail "expected 9 PNGs"
oiiotool --info frames/000002.png | grep -q "4 channel" || fail "mmdec wrote no alpha"
"$bin/mmdec" sprite.mmv --md5 -q > a.md5
"$bin/mmdec" sprite.mmv --verify a.md5 -q || fail "--verify rejected the stream's own MD5s"

# A keyframe (lossless) composited over a background: exactly the render over it.
oiiotool --pattern checker:width=8:height=8:color1=0.9,0.2,0.1:color2=0.1,0.5,0.9 96x64 3 -d uint8 -o bg.png
oiiotool bg.png --ch R,G,B,A=1.0 -o bg_a.png  # "over" wants alpha on both sides
"$bin/mmdec" sprite.mmv --background bg.png -o over -q
oiiotool --info over/000004.png | grep -q "3 channel" || fail "--background wrote alpha"
oiiotool sprite/images/frame_00004.png bg_a.png --over --ch R,G,B -d uint8 -o ref4.png
oiiotool over/000004.png ref4.png --diff >diff4.txt 2>&1 || fail "keyframe composite differs: $(cat diff4.txt)"
# An in-between: close to the render's composite.
oiiotool sprite/images/frame_00002.png bg_a.png --over --ch R,G,B -d uint8 -o ref2.png
oiiotool over/000002.png ref2.png --diff >diff2.txt 2>&1 || true
psnr=$(sed -n 's/.*Peak SNR = \([0-9.]*\).*/\1/p' diff2.txt)
awk -v p="${psnr:-0}" 'BEGIN { exit !(p >= 25) }' || fail "in-between composite too far from the render's: $(cat diff2.txt)"
echo "sprite CLI: in-between composite ${psnr} dB against the render's" 

# Clear errors.
if "$bin/mmenc" sprite/transforms.json --alpha --patches -o x.mmv -q 2>err.txt; then fail "--alpha --patches accepted"; fi
grep -q "do not go together" err.txt || fail "no reason given: $(cat err.txt)"
"$bin/mmscene" --path orbit --frames 3 --size 32x24 -o opaque >/dev/null
if "$bin/mmenc" opaque/transforms.json --alpha -o x.mmv -q 2>err.txt; then fail "--alpha accepted images without alpha"; fi
grep -q "no alpha channel" err.txt || fail "no reason given: $(cat err.txt)"
if "$bin/mmdec" plain.mmv --background bg.png -o x -q 2>err.txt; then fail "--background accepted a stream without alpha"; fi
[ ! -e x.mmv ] || fail "a failed mmenc left a stream behind"
echo "sprite CLI: ok"
