#!/usr/bin/env bash
# Frame rate of the browser player against the native decoder, same stream,
# same machine, same run: a 640x360 orbit (mmscene, mmenc defaults),
# decoded by build/bin/mmdec (--md5, 1 thread and the default threads) and
# by the wasm build in headless Chromium (web/test/bench.js). Not a test.
# Usage: web/bench.sh [BIN_DIR (build/bin)] [FRAMES (60)]
# Needs: the native tools (scripts/build), bash scripts/build-wasm.
set -euo pipefail
cd "$(dirname "$0")/.."
bin=$(cd "${1:-build/bin}" && pwd)
frames=${2:-60}
work=build-wasm/bench
mkdir -p "$work"
stream=$work/orbit_640x360_$frames.mmv
if [ ! -f "$stream" ]; then
  "$bin/mmscene" --path orbit --frames "$frames" --size 640x360 -o "$work/scene" > /dev/null
  "$bin/mmenc" "$work/scene/transforms.json" -o "$stream" > /dev/null 2>&1
fi
echo "stream: $stream ($(stat -c %s "$stream") bytes)"
native() {  # native THREADS: best of 3 runs of mmdec --md5: wall clock of the whole process,
            # and the decoding alone as mmdec reports it (keyframes and in-betweens, ms each)
  local best='' best_dec=''
  for _ in 1 2 3; do
    local s e summary
    s=$(date +%s%N)
    summary=$("$bin/mmdec" "$stream" --md5 --threads "$1" 2>&1 > /dev/null | grep 'decoded')
    e=$(date +%s%N)
    local ms=$(((e - s) / 1000000))
    local dec
    dec=$(echo "$summary" | sed -n 's/.*decoded \([0-9]*\) keyframes (\([0-9.]*\) ms each) and \([0-9]*\) in-betweens (\([0-9.]*\) ms each).*/\1 \2 \3 \4/p' |
      awk '{ printf "%.1f", $1 * $2 + $3 * $4 }')
    if [ -z "$best" ] || [ "$ms" -lt "$best" ]; then best=$ms; fi
    if [ -z "$best_dec" ] || awk -v a="$dec" -v b="$best_dec" 'BEGIN { exit !(a < b) }'; then best_dec=$dec; fi
  done
  awk -v ms="$best" -v dec="$best_dec" -v n="$frames" -v t="$1" 'BEGIN {
    printf "native mmdec --md5 --threads %s: %.1f fps decoding (%.2f ms/frame, as mmdec reports it), %.1f fps whole process (%.2f ms/frame: start, open, MD5s); best of 3\n",
      t, 1000 * n / dec, dec / n, 1000 * n / ms, ms / n }'
}
native 1
native 0
NODE_PATH=$PWD/build-wasm/node/node_modules node web/test/bench.js build-wasm/www "$stream" 3
