#!/usr/bin/env bash
# The second decoder (conformance/second_decoder, written from spec.md alone)
# must reproduce every conformance stream's MD5s: evidence that spec.md, not
# just this code base, defines the output.
set -euo pipefail
root=$1
status=0
for s in "$root"/conformance/streams/*.mmv; do
  name=$(basename "$s" .mmv)
  if python3 "$root/conformance/second_decoder/mmdec_spec.py" "$s" | cmp -s - "$root/conformance/md5/$name.md5"; then
    echo "second decoder: $name matches"
  else
    echo "second decoder: $name DIFFERS from conformance/md5/$name.md5" >&2
    status=1
  fi
done
exit $status
