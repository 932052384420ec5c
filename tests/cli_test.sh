#!/usr/bin/env bash
# The command-line tools end to end: render, encode, decode; MD5s and
# verification; Y4M into ffmpeg; and clear errors that leave nothing behind.
# Usage: cli_test.sh BIN_DIR WORK_DIR
set -euo pipefail
bin=$1
work=$2
rm -rf "$work" && mkdir -p "$work" && cd "$work"
fail() { echo "FAIL: $*" >&2; exit 1; }

"$bin/mmscene" --path orbit --frames 10 --size 96x64 -o scene >/dev/null
"$bin/mmenc" scene/transforms.json -o orbit.mmv --keyint 4 --lossless --stats stats.json -q
[ -s orbit.mmv ] || fail "mmenc wrote no stream"
grep -q '"keyframes": 4' stats.json || fail "stats.json lacks the keyframe count: $(cat stats.json)"

# PNG output, one per frame, lexical order = frame order.
"$bin/mmdec" orbit.mmv -o frames -q
[ "$(ls frames | wc -l)" -eq 10 ] || fail "expected 10 PNGs, got $(ls frames | wc -l)"
[ "$(ls frames | head -1)" = 000000.png ] || fail "first PNG is $(ls frames | head -1)"

# MD5s: stable across runs, checked by --verify, a wrong one caught by frame.
"$bin/mmdec" orbit.mmv --md5 -q > a.md5
"$bin/mmdec" orbit.mmv --md5 -q > b.md5
cmp -s a.md5 b.md5 || fail "two decodes gave different MD5s"
[ "$(wc -l < a.md5)" -eq 10 ] || fail "expected 10 MD5 lines"
# Without -q too: stdout holds the MD5 lines alone (the timing summary goes
# to stderr), so two runs write identical files.
"$bin/mmdec" orbit.mmv --md5 > c.md5 2> c.err
"$bin/mmdec" orbit.mmv --md5 > d.md5 2> /dev/null
cmp -s c.md5 d.md5 || fail "two runs of --md5 (without -q) wrote different files"
cmp -s a.md5 c.md5 || fail "--md5 without -q wrote more than the MD5 lines: $(grep -v '^[0-9a-f]\{32\}  [0-9]*$' c.md5)"
grep -q "mmdec: decoded" c.err || fail "the summary is not on stderr: $(cat c.err)"
"$bin/mmdec" orbit.mmv --verify a.md5 > verify.out 2> /dev/null || fail "--verify rejected the stream's own MD5s"
[ ! -s verify.out ] || fail "--verify wrote to stdout: $(cat verify.out)"
"$bin/mmdec" orbit.mmv --verify a.md5 -q || fail "--verify rejected the stream's own MD5s"
sed '3s/^./0/; 3s/^00/11/' a.md5 > bad.md5
if "$bin/mmdec" orbit.mmv --verify bad.md5 -q 2> verify.err; then fail "--verify accepted a wrong MD5"; fi
grep -q "frame 2" verify.err || fail "--verify did not name frame 2: $(cat verify.err)"

# Seeking with --frames gives the same bytes as a full decode.
"$bin/mmdec" orbit.mmv --md5 --frames 5:6 -q > part.md5
diff <(sed -n '6,7p' a.md5) part.md5 >/dev/null || fail "--frames 5:6 differs from a full decode"

# PSNR against the originals: lossless keyframes are exact.
"$bin/mmdec" orbit.mmv --psnr scene/transforms.json --json psnr.json -q > psnr.txt
grep -q "keyframes inf dB x 4" psnr.txt || fail "keyframes not exact: $(cat psnr.txt)"
grep -q '"psnr_inbetweens"' psnr.json || fail "psnr.json incomplete"

# A view at any t.
"$bin/mmdec" orbit.mmv --face 1 --t 0.37 -o view.png -q
[ -s view.png ] || fail "--t wrote no view"

# Y4M into ffmpeg: every frame arrives.
if command -v ffmpeg >/dev/null; then
  "$bin/mmdec" orbit.mmv --y4m - -q | ffmpeg -hide_banner -nostats -f yuv4mpegpipe -i - -f null - 2> ffmpeg.log
  grep -Eq "frame= *10 " ffmpeg.log || fail "ffmpeg did not decode 10 frames: $(tail -3 ffmpeg.log)"
else
  echo "ffmpeg not installed: skipping the Y4M pipe check" >&2
fi

# Errors name the file and the problem; nothing half-written is left.
if "$bin/mmenc" missing/transforms.json -o never.mmv -q 2> err.txt; then fail "mmenc accepted a missing input"; fi
grep -q "missing/transforms.json" err.txt || fail "mmenc error does not name the file: $(cat err.txt)"
[ ! -e never.mmv ] || fail "mmenc left an output after failing"
head -c 300 orbit.mmv > cut.mmv
if "$bin/mmdec" cut.mmv --md5 -q > /dev/null 2> err.txt; then fail "mmdec accepted a truncated stream"; fi
grep -q "truncated" err.txt || fail "truncation not reported: $(cat err.txt)"
if "$bin/mmdec" orbit.mmv --y4m out.y4m --frames 2:99 -q 2> err.txt; then fail "bad --frames accepted"; fi
[ ! -e out.y4m ] || fail "a failed run left out.y4m"
echo '{"frames": [' > bad.json
if "$bin/mmenc" bad.json -o never.mmv -q 2> err.txt; then fail "mmenc accepted malformed JSON"; fi
grep -q "bad.json: invalid JSON" err.txt || fail "malformed JSON not named: $(cat err.txt)"
if "$bin/mmenc" scene/transforms.json -o no/such/dir/x.mmv -q 2> err.txt; then fail "mmenc wrote nowhere"; fi
grep -q "no/such/dir/x.mmv: cannot write" err.txt || fail "unwritable output not named: $(cat err.txt)"
# A full disk (a 4 KB file-size limit; writes then fail with EFBIG): an
# error naming the file, a non-zero exit, no truncated file left that looks
# valid (OpenImageIO's PNG writer used to leave one and report success).
full() { (trap '' XFSZ; ulimit -f 4; "$@"); }
if full "$bin/mmdec" orbit.mmv -o full/ -q 2> err.txt; then fail "mmdec -o succeeded on a full disk"; fi
grep -q "full/000000.png: cannot write" err.txt || fail "full disk (PNG) not named: $(cat err.txt)"
[ -z "$(ls full)" ] || fail "a full disk left files: $(ls -l full)"
if full "$bin/mmdec" orbit.mmv --y4m full.y4m -q 2> err.txt; then fail "mmdec --y4m succeeded on a full disk"; fi
grep -q "full.y4m: write error" err.txt || fail "full disk (Y4M) not named: $(cat err.txt)"
if full "$bin/mmenc" scene/transforms.json -o full.mmv -q 2> err.txt; then fail "mmenc succeeded on a full disk"; fi
grep -q "full.mmv: cannot write" err.txt || fail "full disk (mmenc) not named: $(cat err.txt)"
[ ! -e full.y4m ] && [ ! -e full.mmv ] || fail "a full disk left a partial output"

# Segments: encoded apart (mmenc --frames) and joined (mmcat), the stream
# decodes to the segments' frames in order; a bad segment is named.
"$bin/mmenc" scene/transforms.json -o seg0.mmv --frames 0:3 --keyint 4 --lossless -q
"$bin/mmenc" scene/transforms.json -o seg1.mmv --frames 4: --keyint 4 --lossless -q
"$bin/mmcat" seg0.mmv seg1.mmv -o joined.mmv -q
"$bin/mmdec" seg0.mmv --md5 -q > seg.md5
"$bin/mmdec" seg1.mmv --md5 -q | awk '{ print $1 "  " $2 + 4 }' >> seg.md5
"$bin/mmdec" joined.mmv --md5 -q > joined.md5
cmp -s seg.md5 joined.md5 || fail "the joined stream differs from its segments"
"$bin/mmdec" joined.mmv --psnr scene/transforms.json -q > joined.txt || fail "joined stream does not match the 10 originals"
if "$bin/mmenc" scene/transforms.json -o never.mmv --frames 5:20 -q 2> err.txt; then fail "--frames past the end accepted"; fi
grep -q "5:20" err.txt || fail "bad --frames not named: $(cat err.txt)"
if "$bin/mmcat" seg0.mmv cut.mmv -o never.mmv -q 2> err.txt; then fail "mmcat accepted a truncated segment"; fi
grep -q "cut.mmv" err.txt || fail "mmcat did not name the bad segment: $(cat err.txt)"
[ ! -e never.mmv ] || fail "a failed mmcat left its output"
cp seg1.mmv seg1.copy
if "$bin/mmcat" seg0.mmv seg1.mmv -o seg1.mmv -q 2> err.txt; then fail "mmcat wrote over its input"; fi
cmp -s seg1.mmv seg1.copy || fail "a refused mmcat changed its input"

ls | grep -q '\.tmp\|\.part' && fail "temporary files left behind: $(ls)"
echo "cli_test: all checks passed"
