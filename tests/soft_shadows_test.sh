#!/usr/bin/env bash
# Soft shadows from an area light (paper 4.3, examples/soft_shadows): the soft
# shadow from 64 shadow maps interpolated between the light's 4 corners must
# be within MAE 0.02 (shadow factor in [0, 1]) of the one from 64 rendered
# maps, and at least 2.5x closer to it than the 4 corner lights alone. The same
# bounds must reject a run whose point lights take the nearest corner's map
# instead of an interpolated one.
# Usage: soft_shadows_test.sh BIN_DIR WORK_DIR
set -euo pipefail
bin=$1
work=$2
rm -rf "$work" && mkdir -p "$work" && cd "$work"
fail() { echo "FAIL: $*" >&2; exit 1; }
args=(--map-size 256 --size 160x120 --lights 64 --max-mae 0.02 --min-gain 2.5)
"$bin/mm_soft_shadows" "${args[@]}" -o out || fail "interpolated shadow maps miss the bounds"
if "$bin/mm_soft_shadows" "${args[@]}" --maps nearest >nearest.txt 2>&1; then
  cat nearest.txt
  fail "the bounds accept nearest-corner shadow maps"
fi
grep FAIL nearest.txt
echo "soft_shadows_test: all checks passed"
