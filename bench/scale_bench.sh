#!/usr/bin/env bash
# scale_bench.sh: does the codec's cost stay linear and its memory flat as a
# sequence grows? Renders mmscene walk at 3840x2160 (by default) for each
# frame count given, encodes it with mmenc and decodes it with mmdec (no
# output: the decode alone, one thread) under /usr/bin/time -v, and prints one
# row per frame count: keyframes, stream bytes, encode and decode seconds per
# frame, CPU seconds, peak RSS of both, and mmdec's in-between decode time per
# frame, also as a multiple of mmbench's floor at that size (a pass reading
# two frames and writing one, caches flushed) when --floor is on.
# A benchmark, not a test. Usage: bench/scale_bench.sh --help
set -euo pipefail

prog=scale_bench.sh
die() { echo "$prog: $*" >&2; exit 1; }
usage() {
  cat <<'EOF'
Usage: bench/scale_bench.sh [options] FRAMES... [-- MMENC_OPTIONS...]

  FRAMES           frame counts of the walk path (e.g. 60 240 960); each is rendered once
                   into OUT/walk_WxH_FRAMES and reused by later runs
  --bin DIR        mmscene, mmenc, mmdec, mmbench (default: build/bin beside this script)
  --out DIR        renders, streams, logs (default: scale-bench)
  --size WxH       frame size (default 3840x2160)
  --path NAME      mmscene path (default walk)
  --threads N      mmdec threads (default 1; mmenc is single-threaded)
  --one-render N   render the path once with N frames and measure its first FRAMES frames
                   (mmenc --frames 0:FRAMES-1): the same motion per frame at every count
  --floor          also run mmbench at this size for the floor (and its own x-floor figure)
  --csv FILE       write the rows as CSV
  -h, --help       this text

Examples (4K renders take 4-25 s a frame on 2 shared cores):
  bench/scale_bench.sh --floor 60 240 960          # the walk rendered at each count
  bench/scale_bench.sh --one-render 60 30 60       # memory growth at the same motion per frame
EOF
}

here=$(dirname "$(realpath "$0")")
bin="$here/../build/bin" out=scale-bench size=3840x2160 path=walk threads=1 floor=0 csv="" one_render=""
counts=() mmenc_opts=()
while [ $# -gt 0 ]; do
  case "$1" in
    -h|--help) usage; exit 0 ;;
    --bin) bin=${2:?--bin needs a directory}; shift 2 ;;
    --out) out=${2:?--out needs a directory}; shift 2 ;;
    --size) size=${2:?--size needs WxH}; shift 2 ;;
    --path) path=${2:?--path needs a name}; shift 2 ;;
    --threads) threads=${2:?--threads needs a number}; shift 2 ;;
    --floor) floor=1; shift ;;
    --one-render) one_render=${2:?--one-render needs a frame count}; shift 2 ;;
    --csv) csv=${2:?--csv needs a file}; shift 2 ;;
    --) shift; mmenc_opts=("$@"); break ;;
    -*) die "unknown option '$1' (see --help)" ;;
    *) [[ $1 =~ ^[1-9][0-9]*$ ]] || die "'$1' is not a frame count"; counts+=("$1"); shift ;;
  esac
done
[ ${#counts[@]} -gt 0 ] || die "no frame count given (e.g. $prog 60)"
[[ $size =~ ^[1-9][0-9]*x[1-9][0-9]*$ ]] || die "--size '$size' is not WxH"
if [ -n "$one_render" ]; then
  [[ $one_render =~ ^[1-9][0-9]*$ ]] || die "--one-render '$one_render' is not a frame count"
  for n in "${counts[@]}"; do [ "$n" -le "$one_render" ] || die "$n frames: more than --one-render $one_render"; done
fi
[ -x /usr/bin/time ] || die "/usr/bin/time: not installed (Debian: time)"
for t in mmscene mmenc mmdec; do [ -x "$bin/$t" ] || die "$bin/$t: not found (build first, or --bin DIR)"; done
[ "$floor" -eq 0 ] || [ -x "$bin/mmbench" ] || die "$bin/mmbench: not found (needed by --floor)"
bin=$(realpath "$bin")
mkdir -p "$out" || die "$out: cannot create"
out=$(realpath "$out")

# Figures from a /usr/bin/time -v log.
tv() { grep -F "$2" "$1" | head -1 | awk -F': ' '{print $2}'; }
wall_s() { tv "$1" "Elapsed (wall clock) time" | awk -F: '{ s = 0; for (i = 1; i <= NF; i++) s = s * 60 + $i; print s }'; }
cpu_s() { echo "$(tv "$1" "User time (seconds)") $(tv "$1" "System time (seconds)")" | awk '{print $1 + $2}'; }
rss_mb() { tv "$1" "Maximum resident set size (kbytes)" | awk '{printf "%.0f", $1 / 1024}'; }

floor_ms="" bench_x=""
if [ "$floor" -eq 1 ]; then
  echo "$prog: mmbench at $size ($path, threshold 1, no peers) for the floor..." >&2
  "$bin/mmbench" --sizes "$size" --paths "$path" --thresholds 1 --no-peers --no-memory --no-encoder-speed \
    --reps 3 > "$out/mmbench_$size.log" 2>&1 || die "mmbench failed: see $out/mmbench_$size.log"
  floor_ms=$(sed -n "s/^floor at $size: \([0-9.]*\) ms from memory.*/\1/p" "$out/mmbench_$size.log" | head -1)
  [ -n "$floor_ms" ] || die "no floor in $out/mmbench_$size.log"
fi

rows=()
render() {  # render N: the path with N frames, once, into $out
  local n=$1 scene="$out/${path}_${size}_$1"
  if [ ! -f "$scene/transforms.json" ] || [ "$(ls "$scene/images" 2> /dev/null | wc -l)" -ne "$n" ]; then
    echo "$prog: rendering $path, $n frames at $size -> $scene" >&2
    rm -rf "$scene"
    /usr/bin/time -v "$bin/mmscene" --path "$path" --frames "$n" --size "$size" -o "$scene" \
      > "$out/render_$n.log" 2>&1 || die "mmscene failed: see $out/render_$n.log"
  fi
}
for n in "${counts[@]}"; do
  if [ -n "$one_render" ]; then
    render "$one_render"
    scene="$out/${path}_${size}_$one_render" range=(--frames "0:$((n - 1))") tag="${one_render}_first$n"
  else
    render "$n"
    scene="$out/${path}_${size}_$n" range=() tag=$n
  fi
  stream="$out/${path}_${size}_$tag.mmv"
  echo "$prog: mmenc, $n frames${range[*]:+ (${range[*]} of $scene)}" >&2
  /usr/bin/time -v "$bin/mmenc" "$scene/transforms.json" "${range[@]+"${range[@]}"}" -o "$stream" \
    --stats "$out/stats_$tag.json" -q "${mmenc_opts[@]+"${mmenc_opts[@]}"}" > "$out/mmenc_$tag.log" 2>&1 ||
    die "mmenc failed: see $out/mmenc_$tag.log"
  echo "$prog: mmdec, $n frames" >&2
  /usr/bin/time -v "$bin/mmdec" "$stream" --threads "$threads" > "$out/mmdec_$tag.log" 2>&1 ||
    die "mmdec failed: see $out/mmdec_$tag.log"
  keys=$(python3 -c 'import json,sys; print(json.load(open(sys.argv[1]))["keyframes"])' "$out/stats_$tag.json")
  bytes=$(stat -c %s "$stream")
  enc_wall=$(wall_s "$out/mmenc_$tag.log") enc_cpu=$(cpu_s "$out/mmenc_$tag.log") enc_rss=$(rss_mb "$out/mmenc_$tag.log")
  dec_wall=$(wall_s "$out/mmdec_$tag.log") dec_cpu=$(cpu_s "$out/mmdec_$tag.log") dec_rss=$(rss_mb "$out/mmdec_$tag.log")
  # "mmdec: decoded K keyframes (X ms each) and N in-betweens (Y ms each)"
  between_ms=$(sed -n 's/.* in-betweens (\([0-9.]*\) ms each).*/\1/p' "$out/mmdec_$tag.log" | tail -1)
  key_ms=$(sed -n 's/.*keyframes (\([0-9.]*\) ms each).*/\1/p' "$out/mmdec_$tag.log" | tail -1)
  x_floor="n/a"
  [ -z "$floor_ms" ] || [ -z "$between_ms" ] || x_floor=$(awk -v a="$between_ms" -v b="$floor_ms" 'BEGIN { printf "%.1f", a / b }')
  rows+=("$(awk -v n="$n" -v k="$keys" -v by="$bytes" -v ew="$enc_wall" -v ec="$enc_cpu" -v er="$enc_rss" \
    -v dw="$dec_wall" -v dc="$dec_cpu" -v dr="$dec_rss" -v km="${key_ms:-nan}" -v bm="${between_ms:-nan}" -v xf="$x_floor" \
    'BEGIN { printf "%d,%d,%d,%.2f,%.1f,%.1f,%.3f,%.1f,%.1f,%s,%s,%s,%d,%d", n, k, by, ew / n, ew, ec, dw / n, dw, dc, km, bm, xf, er, dr }')")
done

header="frames,keyframes,bytes,enc_s_per_frame,enc_wall_s,enc_cpu_s,dec_s_per_frame,dec_wall_s,dec_cpu_s,dec_key_ms,dec_between_ms,between_x_floor,enc_peak_rss_mb,dec_peak_rss_mb"
echo
[ -z "$one_render" ] || echo "frames: the first FRAMES frames of one $one_render-frame render (mmenc --frames 0:FRAMES-1)"
echo "mmscene $path at $size; mmenc ${mmenc_opts[*]:-(defaults)}; mmdec --threads $threads (decode only, no output)"
if [ -n "$floor_ms" ]; then
  echo "floor at $size (mmbench): $floor_ms ms from memory; between_x_floor = mmdec's in-between ms over it"
  # Its rows: method path size thr mod mode th blocks/px enc_ms dec_ms cpu_ms x_floor psnr_dB
  awk -v size="$size" -v p="$path" '$1 == "mm" && $2 == p && $3 == size && $4 == 1 && $6 == "bilinear" && $7 == 1 {
    printf "mmbench in-between (mm::core::synthesize, steady state, %s, 1 px, bilinear, 1 thread): %s ms = %s floor, %s dB\n",
      p, $10, $12, $13 }' "$out/mmbench_$size.log"
fi
{
  echo "$header"
  printf '%s\n' "${rows[@]}"
} | if command -v column > /dev/null; then column -t -s,; else cat; fi
[ -z "$csv" ] || { echo "$header"; printf '%s\n' "${rows[@]}"; } > "$csv"
echo "load average at the end: $(cut -d' ' -f1-3 /proc/loadavg) on $(nproc) cores"
