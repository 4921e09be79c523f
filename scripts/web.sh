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
# seconds: cargo's own check, then wasm-bindgen and wasm-opt only for a module
# that changed.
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

mkdir -p dist
# Two modules, one backend each: the WebGPU build (the default features), and
# the WebGL2 build that main.js fetches only where navigator.gpu gives no
# adapter. One module with both was 2.93 MB gzipped; see the README's figures.
# The WebGPU module uses WebAssembly SIMD, which every browser with WebGPU
# runs: egui's rasteriser (vello_cpu through fearless_simd) then compiles its
# SIMD path instead of the scalar emulation that was 40 % of the module's
# code. The WebGL2 module, for older browsers too, stays without.
WASM_SIMD=1 make_module casimir
make_module casimir-webgl --no-default-features --features webgl
cp web/* dist/
rm -f dist/.module-stamp
# Precompressed copies: scripts/serve.py sends them as a static host would.
for m in casimir casimir-webgl; do
  gzip -9 -k -f -n "dist/${m}_bg.wasm"
  raw=$(stat -c %s "dist/${m}_bg.wasm"); gz=$(stat -c %s "dist/${m}_bg.wasm.gz")
  echo "==> dist/${m}_bg.wasm: $(awk -v b="$raw" 'BEGIN{printf "%.2f MB", b/1e6}') raw, $(awk -v b="$gz" 'BEGIN{printf "%.2f MB", b/1e6}') gzipped"
done
[ "$build_only" = 1 ] && exit 0
echo "==> serving http://127.0.0.1:$port (Ctrl-C stops)"
exec python3 scripts/serve.py --port "$port" dist
