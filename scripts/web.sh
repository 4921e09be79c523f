#!/usr/bin/env bash
# Builds the browser demo into dist/ and serves it on http://127.0.0.1:8080.
#
#   scripts/web.sh              build (if anything changed) and serve
#   scripts/web.sh --port N     serve on another port
#   scripts/web.sh --build-only write dist/ and exit
#
# Installs what it needs: the wasm32 target route (rustup's, or Debian's
# rustc-web with build-std), wasm-bindgen-cli at exactly the crate's version,
# and wasm-opt from npm's binaryen. A second run with nothing changed takes
# seconds: cargo's own check, then wasm-bindgen and wasm-opt only if the
# module changed.
set -euo pipefail
cd "$(dirname "$0")/.."
source scripts/lib.sh

port=8080
build_only=0
while [ $# -gt 0 ]; do
  case "$1" in
    --port) port="${2:?--port needs a number}"; shift 2 ;;
    --port=*) port="${1#--port=}"; shift ;;
    --build-only) build_only=1; shift ;;
    -h|--help) sed -n '2,12p' "$0"; exit 0 ;;
    *) echo "scripts/web.sh: unknown option '$1' (try --help)" >&2; exit 2 ;;
  esac
done
case "$port" in ''|*[!0-9]*) echo "scripts/web.sh: --port: '$port' is not a number" >&2; exit 2 ;; esac

echo "==> building the wasm module (release)"
build_wasm --release --lib
wasm="$WASM_TARGET_DIR/wasm32-unknown-unknown/release/casimir.wasm"
mkdir -p dist
stamp=dist/.module-stamp
if [ ! -f dist/casimir_bg.wasm ] || [ ! -f "$stamp" ] || [ "$wasm" -nt "$stamp" ]; then
  ensure_wasm_bindgen
  ensure_node_modules
  echo "==> wasm-bindgen"
  rm -rf target/web-bindgen
  wasm-bindgen --target web --no-typescript --out-dir target/web-bindgen --out-name casimir "$wasm"
  echo "==> wasm-opt -Oz (about a minute and a half)"
  tests/browser/node_modules/.bin/wasm-opt -Oz \
    --enable-bulk-memory --enable-nontrapping-float-to-int --enable-sign-ext \
    --enable-mutable-globals --enable-reference-types --enable-multivalue \
    target/web-bindgen/casimir_bg.wasm -o dist/casimir_bg.wasm
  cp target/web-bindgen/casimir.js dist/casimir.js
  touch "$stamp"
fi
cp web/* dist/
raw=$(stat -c %s dist/casimir_bg.wasm)
gz=$(gzip -9 -c dist/casimir_bg.wasm | wc -c)
echo "==> dist/ ready: casimir_bg.wasm $(awk -v b="$raw" 'BEGIN{printf "%.2f MB", b/1e6}') raw, $(awk -v b="$gz" 'BEGIN{printf "%.2f MB", b/1e6}') gzipped"
[ "$build_only" = 1 ] && exit 0
echo "==> serving http://127.0.0.1:$port (Ctrl-C stops)"
exec python3 scripts/serve.py --port "$port" dist
