#!/usr/bin/env bash
# ctest's web_player (label web): web/test/web_test.js in headless Chromium
# on the wasm build. Exit 77 (skipped) when something it needs is absent:
# node, Debian's chromium, scripts/build-wasm's site or its node modules.
# Usage: web_test.sh WASM_DIR BIN_DIR WORK_DIR
set -uo pipefail
here=$(cd "$(dirname "$0")" && pwd)
root=$(cd "$here/../.." && pwd)
wasm=$1 bin=$2 work=$3
command -v node > /dev/null || { echo "web_test: SKIP: node not found"; exit 77; }
[ -x "${CHROMIUM:-/usr/bin/chromium}" ] || { echo "web_test: SKIP: no chromium (scripts/install-deps)"; exit 77; }
[ -f "$wasm/www/mmdec.wasm" ] || { echo "web_test: SKIP: no $wasm/www/mmdec.wasm (bash scripts/build-wasm)"; exit 77; }
[ -d "$wasm/node/node_modules/puppeteer-core" ] || { echo "web_test: SKIP: no node modules (bash scripts/build-wasm)"; exit 77; }
NODE_PATH=$wasm/node/node_modules exec node "$here/web_test.js" "$wasm/www" "$root/conformance" "$bin/mmdec" "$work"
