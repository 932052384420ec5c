#!/usr/bin/env bash
# mmplan (issue 18): plans the renders of an mmscene sequence from its cameras
# and depth; the JSON and the 'keyframes:' line agree and are well formed; a
# frame without depth, a missing file and a bad option are errors (exit 2)
# naming what is wrong.
# Usage: mmplan_cli_test.sh BIN_DIR WORK_DIR
set -euo pipefail
bin=$1
work=$2
rm -rf "$work" && mkdir -p "$work" && cd "$work"
fail() { echo "FAIL: $*" >&2; exit 1; }
py=/usr/bin/python3
[ -x "$py" ] || py=$(command -v python3) || { echo "python3 not installed: skipped"; exit 77; }

"$bin/mmscene" --path dolly --frames 12 --size 96x64 -o scene >/dev/null
"$bin/mmplan" scene/transforms.json -o plan.json --max-keyint 8 >out.txt || fail "mmplan failed: $(cat out.txt)"
if compgen -G "plan.json.tmp*" >/dev/null; then fail "a temporary file was left behind"; fi
"$py" - <<'PY' || fail "plan.json: $(cat plan.json)"
import json
p = json.load(open("plan.json"))
assert p["frames"] == 12 and p["width"] == 96 and p["height"] == 64, p
k = p["keyframes"]
assert k[0] == 0 and k[-1] == 11, k
assert all(b > a and b - a <= 8 for a, b in zip(k, k[1:])), k
u = p["unseen_pixels"]
assert len(u) == 12 and all(u[i] == 0 for i in k), u
assert all(0 <= x <= 96 * 64 for x in u), u
assert p["pixels_if_every_frame"] == 12 * 96 * 64
assert p["pixels_to_render"] == len(k) * 96 * 64 + sum(u), p
assert abs(p["share"] - p["pixels_to_render"] / p["pixels_if_every_frame"]) < 1e-9
assert p["share"] < 1, p["share"]
line = [l for l in open("out.txt") if l.startswith("keyframes: ")]
assert line == ["keyframes: " + ",".join(map(str, k)) + "\n"], (line, k)
PY
grep -q "^mmplan: 12 frames of 96x64" out.txt || fail "no summary line: $(cat out.txt)"
"$bin/mmplan" scene/transforms.json --quiet >quiet.txt || fail "--quiet failed"
[ "$(wc -l <quiet.txt)" = 1 ] && grep -q "^keyframes: 0," quiet.txt || fail "--quiet: $(cat quiet.txt)"

# A frame that was not rendered and has no depth either: named, with the cure.
"$py" - <<'PY'
import json
d = json.load(open("scene/transforms.json"))
f = d["frames"][5]
f.pop("file_path"); f.pop("depth_file_path")
d.setdefault("w", 96); d.setdefault("h", 64)
json.dump(d, open("scene/nodepth.json", "w"), indent=2)
PY
set +e
"$bin/mmplan" scene/nodepth.json >/dev/null 2>err.txt
status=$?
set -e
[ $status = 2 ] || fail "a frame without depth: exit $status, not 2: $(cat err.txt)"
grep -q "nodepth.json" err.txt && grep -q "frame 5" err.txt && grep -q -- "--depth-only" err.txt ||
  fail "the error does not name the file, frame 5 and mmscene --depth-only: $(cat err.txt)"

# A missing input and a bad option: exit 2, never a crash.
set +e
"$bin/mmplan" missing/transforms.json >/dev/null 2>err.txt
status=$?
set -e
[ $status = 2 ] && grep -q "missing/transforms.json" err.txt || fail "missing input: exit $status: $(cat err.txt)"
set +e
"$bin/mmplan" scene/transforms.json --max-keyint 0 >/dev/null 2>err.txt
status=$?
set -e
[ $status = 2 ] && grep -q -- "--max-keyint" err.txt || fail "--max-keyint 0: exit $status: $(cat err.txt)"
echo "mmplan_cli: OK"
