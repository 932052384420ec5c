#!/usr/bin/env bash
# The RD matrix behind a before/after comparison: mm_rd_bench over the mmscene
# paths x supersample x the peers' pixel format (plus, if given, a rendered
# sequence such as a Blender render), then the default-settings summary of
# each path. Run it once with the old tools and once with the new ones
# (--bin) and compare the two OUT/summary.md.
#
#   bench/rd_matrix.sh --bin DIR --out OUT [--blender-dir DIR] [--bench PROG]
#                      [--paths slide,orbit,dolly,pan,walk] [--size 640x360]
#                      [--frames 48] [--points 5] [--supersample "1 3"]
#                      [--pix-fmts "yuv420p gbrp"] [--no-summary] [--report-only]
#
#   --bin DIR          mmscene, mmenc, mmdec to measure (mm_rd_bench --bin)
#   --out OUT          where everything goes (created; existing files overwritten)
#   --blender-dir DIR  a sequence in mmenc's input layout (scripts/render-blender
#                      DIR --frames 48 --size 640x360 --samples 16), measured with
#                      --scene-dir at each pixel format; it is only read
#   --bench PROG       the mm_rd_bench to run (default: build-bench/bin/mm_rd_bench,
#                      else build/bin/mm_rd_bench of this checkout); it must know
#                      --pix-fmt gbrp and --scene-dir, so not an old --bin's copy
#   --no-summary       no default-settings encodes
#   --report-only      measure nothing: rewrite OUT/summary.md from what OUT holds
#   the rest:          mm_rd_bench's options of the same name; the defaults are the
#                      matrix of the baseline (/tmp/rd_before): 5 paths at 640x360,
#                      48 frames, 5 RD points per codec, supersample 1 and 3,
#                      peers fed yuv420p and gbrp (20 path runs, about 80 min of a
#                      2-core machine, plus about 10 min for a 48-frame Blender
#                      sequence at both pixel formats)
#
# Outputs in OUT, one set per run, named by path set, supersample and pixel format
# (SET is "5paths" for the default paths, else the paths joined with '-'):
#   rd_SET_ssK_FMT.{txt,csv,png,log}   mm_rd_bench's tables (stdout), CSV, chart, progress (stderr)
#   rd_blender_NAME_FMT.{txt,csv,png,log}   the same for --blender-dir (NAME: its basename)
#   summary/                           the default-settings encodes: PATH_ssK.{mmv.log,stats.json,psnr.json}
#   summary.md                         BD-rate tables of every run, and per path (and the Blender
#                                      sequence) at default mmenc settings: stream, keyframe, map
#                                      bytes, blocks, blocks per pixel, map bytes per block, PSNR
#   timings.txt                        wall time of each step
#   work/                              renders (work/ssK/PATH/scene, kept for the summary)
# Every command runs under nice -n 10, one at a time.
set -euo pipefail
repo=$(cd "$(dirname "$0")/.." && pwd)
bin="" out="" blender="" bench=""
paths=slide,orbit,dolly,pan,walk size=640x360 frames=48 points=5 supersample="1 3"
pix_fmts="yuv420p gbrp" summary=1 measure=1
while [ $# -gt 0 ]; do
  case $1 in
    --bin) bin=$2; shift 2 ;;
    --out) out=$2; shift 2 ;;
    --blender-dir) blender=$2; shift 2 ;;
    --bench) bench=$2; shift 2 ;;
    --paths) paths=$2; shift 2 ;;
    --size) size=$2; shift 2 ;;
    --frames) frames=$2; shift 2 ;;
    --points) points=$2; shift 2 ;;
    --supersample) supersample=$2; shift 2 ;;
    --pix-fmts) pix_fmts=$2; shift 2 ;;
    --no-summary) summary=0; shift ;;
    --report-only) measure=0; shift ;;
    -h|--help) sed -n '2,/^set -euo/p' "$0" | sed '$d; s/^# \{0,1\}//'; exit 0 ;;
    *) echo "rd_matrix.sh: unknown argument '$1' (--help)" >&2; exit 2 ;;
  esac
done
[ -n "$out" ] && { [ -n "$bin" ] || [ $measure = 0 ]; } ||
  { echo "usage: bench/rd_matrix.sh --bin DIR --out OUT [...] (--help)" >&2; exit 2; }
[ $measure = 1 ] || [ -d "$out" ] || { echo "rd_matrix.sh: no $out" >&2; exit 1; }

# Everything measured: the bench runs, then the default-settings encodes.
measure_all() {
  for t in mmscene mmenc mmdec; do [ -x "$bin/$t" ] || { echo "rd_matrix.sh: no $bin/$t" >&2; exit 1; }; done
  if [ -z "$bench" ]; then
    for b in "$repo/build-bench/bin/mm_rd_bench" "$repo/build/bin/mm_rd_bench"; do
      [ -x "$b" ] && { bench=$b; break; }
    done
  fi
  [ -n "$bench" ] && [ -x "$bench" ] || { echo "rd_matrix.sh: no mm_rd_bench (--bench)" >&2; exit 1; }
  "$bench" --help | grep -q -- --scene-dir || { echo "rd_matrix.sh: $bench has no --scene-dir (too old)" >&2; exit 1; }
  [ -z "$blender" ] || [ -f "$blender/transforms.json" ] || { echo "rd_matrix.sh: no $blender/transforms.json" >&2; exit 1; }
  set_name=$([ "$paths" = slide,orbit,dolly,pan,walk ] && echo 5paths || echo "${paths//,/-}")
  mkdir -p "$out"
  out=$(cd "$out" && pwd)
  timings=$out/timings.txt
  { echo "# rd_matrix.sh $(date -u +%FT%TZ): bin $bin, bench $bench"
    echo "# paths $paths, $size, $frames frames, $points points, supersample $supersample, pix fmts $pix_fmts${blender:+, blender $blender}"
    echo "# load at start: $(cut -d' ' -f1-3 /proc/loadavg)"; } > "$timings"

  step() {  # step NAME COMMAND...: runs it niced, appends its wall time to timings.txt
    local name=$1 t0=$SECONDS
    shift
    echo "rd_matrix.sh: $name ..." >&2
    nice -n 10 "$@"
    echo "$name $((SECONDS - t0)) s (load $(cut -d' ' -f1-3 /proc/loadavg))" >> "$timings"
  }

  # What --keep leaves besides the renders: streams, decoded frames, Y4M, raw RGB.
  prune() { find "$1" -mindepth 2 -maxdepth 2 -type d ! -name scene -exec rm -rf {} +; }

  for ss in $supersample; do
    work=$out/work/ss$ss
    mkdir -p "$work"
    for fmt in $pix_fmts; do
      tag=rd_${set_name}_ss${ss}_$fmt
      # --keep: the second pixel format reuses the renders of the first, and the summary too.
      step "$tag" sh -c '"$@" > "$0.txt" 2> "$0.log"' "$out/$tag" "$bench" --bin "$bin" --out "$work" --keep \
        --csv "$out/$tag.csv" --paths "$paths" --size "$size" --frames "$frames" --supersample "$ss" \
        --points "$points" --pix-fmt "$fmt"
      [ ! -f "$work/rd.png" ] || mv "$work/rd.png" "$out/$tag.png"
      prune "$work"
    done
  done
  if [ -n "$blender" ]; then
    name=$(basename "$(cd "$blender" && pwd)")
    for fmt in $pix_fmts; do
      tag=rd_blender_${name}_$fmt
      step "$tag" sh -c '"$@" > "$0.txt" 2> "$0.log"' "$out/$tag" "$bench" --bin "$bin" --out "$out/work/blender" \
        --csv "$out/$tag.csv" --scene-dir "$blender" --points "$points" --pix-fmt "$fmt"
      [ ! -f "$out/work/blender/rd.png" ] || mv "$out/work/blender/rd.png" "$out/$tag.png"
    done
  fi

  # Default mmenc settings on the same renders: sizes by part, blocks, PSNR.
  if [ "$summary" = 1 ]; then
    mkdir -p "$out/summary"
    encode() {  # encode NAME TRANSFORMS
      local s=$out/summary/$1
      step "summary $1" sh -c '"$1" "$3" -o "$0.mmv" --stats "$0.stats.json" 2> "$0.mmv.log" &&
        "$2" "$0.mmv" -q --psnr "$3" --json "$0.psnr.json"' "$s" "$bin/mmenc" "$bin/mmdec" "$2"
      rm -f "$s.mmv"
      echo "$1" >> "$out/summary/order.txt"
    }
    rm -f "$out/summary/order.txt"
    for ss in $supersample; do
      for p in ${paths//,/ }; do encode "${p}_ss$ss" "$out/work/ss$ss/$p/scene/transforms.json"; done
    done
    if [ -n "$blender" ]; then
      name=$(basename "$(cd "$blender" && pwd)")
      # The frames the bench used: its copy of transforms.json when some files were missing.
      t=$out/work/blender/$name/input/transforms.json
      [ -f "$t" ] || t=$blender/transforms.json
      encode "blender_$name" "$t"
    fi
  fi
}
[ "$measure" = 0 ] || measure_all

python3 - "$out" "$pix_fmts" <<'EOF'
import csv, glob, json, os, re, sys
out, fmt_order = sys.argv[1], sys.argv[2].split()
lines = [f"# RD matrix ({os.path.basename(out)})", ""]
if os.path.exists(os.path.join(out, "timings.txt")):
    with open(os.path.join(out, "timings.txt")) as f:
        lines += ["```"] + [l.rstrip() for l in f] + ["```", ""]
# BD-rate of ours against each peer, every run: a row per path, a column per run and peer.
runs = sorted(glob.glob(os.path.join(out, "rd_*.csv")))
if runs:
    lines += ["## BD-rate of ours against each peer", "",
              "VCEG-M33 on RGB PSNR; negative = ours needs less rate; [overlapping PSNR interval, dB]. "
              "Rows: path (ssK: mmscene --supersample K), columns: the peers' pixel format.", ""]
    cells, fmts, peers = {}, [], []
    for run in runs:
        with open(run, newline="") as f:
            for r in csv.DictReader(f):
                if r["record"] != "bdrate":
                    continue
                peer = r["codec"].removeprefix("ours vs ")
                row = r["path"] + (f" ss{r['supersample']}" if r["supersample"] else "")
                fmt = r["pix_fmt"]
                fmts += [fmt] if fmt not in fmts else []
                peers += [peer] if peer not in peers else []
                cells[(row, fmt, peer)] = (f"{float(r['bd_rate_pct']):+.1f}% [{float(r['overlap_lo_db']):.2f}, "
                                           f"{float(r['overlap_hi_db']):.2f}]" if r["bd_rate_pct"] else r["bd_failure"])
    fmts.sort(key=lambda f: fmt_order.index(f) if f in fmt_order else len(fmt_order))  # --pix-fmts' order
    rows = list(dict.fromkeys(k[0] for k in cells))
    rows.sort(key=lambda r: (" ss" not in r, r.split(" ")[-1] if " ss" in r else ""))  # stable: path order kept
    cols = [(f, p) for f in fmts for p in peers]
    lines.append("| path | " + " | ".join(f"{p} ({f})" for f, p in cols) + " |")
    lines.append("|---" * (len(cols) + 1) + "|")
    for row in rows:
        lines.append(f"| {row} | " + " | ".join(cells.get((row, f, p), "-") for f, p in cols) + " |")
    lines.append("")
# Default settings.
order = os.path.join(out, "summary", "order.txt")  # the encodes in their order: ss1 paths, ss3 paths, Blender
stats = ([os.path.join(out, "summary", l.strip() + ".stats.json") for l in open(order) if l.strip()]
         if os.path.exists(order) else sorted(glob.glob(os.path.join(out, "summary", "*.stats.json"))))
if stats:
    lines += ["## Default mmenc settings", "",
              "mmenc with no options (AV1 keyframes --quality 80, --keyint auto, --psnr-target 35); "
              "bytes from mmenc --stats (keyframes / maps / other as mmenc's summary prints them), PSNR from "
              "mmdec --psnr. blocks/px = blocks / pixels covered by blocks (1 / mmenc's px/block); "
              "blocks/frame px = blocks / (width x height x frames).", "",
              "| path | frames | keyframes | stream bytes | keyframe bytes | map bytes | other bytes | blocks | "
              "blocks/px | blocks/frame px | map bytes/block | in-between PSNR | keyframe PSNR | PSNR |",
              "|---|---|---|---|---|---|---|---|---|---|---|---|---|---|"]
    for s in stats:
        name = os.path.basename(s)[:-len(".stats.json")]
        st = json.load(open(s))
        ps = json.load(open(s[:-len(".stats.json")] + ".psnr.json"))
        b = st.get("bytes", {})
        blocks = st.get("blocks", 0)
        ppb = st.get("pixels_per_block") or 0
        frame_px = st.get("width", 0) * st.get("height", 0) * st.get("frames", 0)
        other = b.get("other", b.get("total", 0) - b.get("keyframes", 0) - b.get("maps", 0))
        lines.append(f"| {name} | {st.get('frames')} | {st.get('keyframes')} | {b.get('total')} | {b.get('keyframes')} | "
                     f"{b.get('maps')} | {other} | {blocks} | {1 / ppb if ppb else float('nan'):.4f} | "
                     f"{blocks / frame_px if frame_px else float('nan'):.4f} | {st.get('map_bytes_per_block', float('nan')):.3f} | "
                     f"{ps.get('psnr_inbetweens', float('nan')):.2f} | {ps.get('psnr_keyframes', float('nan')):.2f} | "
                     f"{ps.get('psnr', float('nan')):.2f} |")
    lines += ["", "mmenc's summaries:", "```"]
    for s in stats:
        with open(s[:-len(".stats.json")] + ".mmv.log") as f:
            last = [l.strip() for l in f if l.startswith("mmenc:")]
        lines.append(f"{os.path.basename(s)[:-len('.stats.json')]}: " + (last[-1] if last else "?"))
    lines += ["```", ""]
with open(os.path.join(out, "summary.md"), "w") as f:
    f.write("\n".join(lines))
print(f"wrote {os.path.join(out, 'summary.md')}")
EOF
