# Shared helpers for scripts/*.sh: detect what the machine has and install what
# it lacks, so the README's commands work on a fresh machine. Sourced, not run.

# Run as root if we are, else through sudo when it exists.
as_root() {
  if [ "$(id -u)" = 0 ]; then "$@"; elif command -v sudo >/dev/null; then sudo "$@"; else
    echo "error: '$*' needs root; install the packages by hand" >&2; return 1; fi
}

# apt_ensure PKG... : install the Debian packages that are missing (no-op elsewhere).
apt_ensure() {
  command -v dpkg-query >/dev/null || return 0
  local missing=()
  for p in "$@"; do
    dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
  done
  [ ${#missing[@]} -eq 0 ] && return 0
  echo "==> installing Debian packages: ${missing[*]}"
  as_root env DEBIAN_FRONTEND=noninteractive apt-get update -q >/dev/null
  as_root env DEBIAN_FRONTEND=noninteractive apt-get install -y -q "${missing[@]}" >/dev/null
}

# The wasm-bindgen version pinned in Cargo.lock.
wasm_bindgen_version() {
  awk '/^name = "wasm-bindgen"$/ { getline; gsub(/version = |"/, ""); print; exit }' Cargo.lock
}

# Make sure wasm-bindgen-cli at exactly the crate's version is on PATH.
ensure_wasm_bindgen() {
  local want; want=$(wasm_bindgen_version)
  export PATH="$HOME/.cargo/bin:$PATH"
  if ! wasm-bindgen --version 2>/dev/null | grep -qF "$want"; then
    echo "==> installing wasm-bindgen-cli $want (about 3 minutes, once)"
    cargo install wasm-bindgen-cli --version "$want" --locked --quiet
  fi
}

# Node packages for the browser test and wasm-opt (tests/browser/package.json).
ensure_node_modules() {
  command -v npm >/dev/null || apt_ensure nodejs npm
  if [ ! -x tests/browser/node_modules/.bin/wasm-opt ] || [ ! -d tests/browser/node_modules/playwright-core ]; then
    echo "==> installing node packages (binaryen, playwright-core)"
    (cd tests/browser && npm install --no-audit --no-fund --silent)
  fi
}

# Build the library for wasm32 in release: rustup's target where installed,
# otherwise Debian's rustc-web with build-std. Prints the .wasm path.
# WASM_SIMD=1 builds with WebAssembly SIMD (+simd128) in a target folder of
# its own (so the two modules' builds do not undo each other's).
# Usage: build_wasm [cargo args...]
build_wasm() {
  local suffix="" flags="${RUSTFLAGS:-}"
  if [ "${WASM_SIMD:-0}" = 1 ]; then
    suffix="-simd"; flags="${flags:+$flags }-C target-feature=+simd128"
  fi
  if command -v rustup >/dev/null && rustup target list --installed 2>/dev/null | grep -qx wasm32-unknown-unknown; then
    env ${flags:+"RUSTFLAGS=$flags"} cargo build --target wasm32-unknown-unknown --target-dir "target/wasm-rustup$suffix" "$@" >&2
    WASM_TARGET_DIR="target/wasm-rustup$suffix"
  else
    apt_ensure rustc-web cargo-web rust-web-src lld-22
    env ${flags:+"RUSTFLAGS=$flags"} RUSTC=/usr/bin/rustc RUSTC_BOOTSTRAP=1 CARGO_UNSTABLE_BUILD_STD=std,panic_abort \
      /usr/bin/cargo build --target wasm32-unknown-unknown --target-dir "target/wasm$suffix" "$@" >&2
    WASM_TARGET_DIR="target/wasm$suffix"
  fi
  export WASM_TARGET_DIR
}
# make_module NAME [cargo feature args...]: builds one of the page's modules in
# the size profile and writes dist/NAME.js and dist/NAME_bg.wasm (bindgen, then
# wasm-opt -O1), unless the linked module is byte-identical to the last one.
# Measured on the WebGPU module: -O1 takes 24 s and gzips to 1.49 MB; -Oz took
# 8 minutes for 1.59 MB (smaller raw, but it compresses worse). On 2026-12-18,
# before SIMD: -O1 1.64 MB in 80 s, -O2 1.73 MB, -Os 1.74 MB in 444 s.
make_module() {
  local name=$1; shift
  echo "==> building the $name module (profile wasm-release${*:+, $*})"
  build_wasm --profile wasm-release --lib "$@"
  local wasm="$WASM_TARGET_DIR/wasm32-unknown-unknown/wasm-release/casimir.wasm"
  local keep="target/web-modules/$name.wasm"
  if [ -f "dist/${name}_bg.wasm" ] && [ -f "$keep" ] && cmp -s "$wasm" "$keep"; then
    echo "    unchanged since the last build"
    return
  fi
  ensure_wasm_bindgen
  ensure_node_modules
  rm -rf target/web-bindgen
  wasm-bindgen --target web --no-typescript --out-dir target/web-bindgen --out-name "$name" "$wasm"
  echo "==> wasm-opt -O1 $name"
  tests/browser/node_modules/.bin/wasm-opt -O1 --strip-debug --strip-producers \
    --enable-simd --enable-bulk-memory --enable-nontrapping-float-to-int --enable-sign-ext \
    --enable-mutable-globals --enable-reference-types --enable-multivalue \
    "target/web-bindgen/${name}_bg.wasm" -o "dist/${name}_bg.wasm"
  cp "target/web-bindgen/$name.js" "dist/$name.js"
  mkdir -p target/web-modules
  cp "$wasm" "$keep"
}

# pip_ensure MODULE... : install the Python modules that do not import
# (pandas and polars for the CSV readers' test), for this user.
pip_ensure() {
  local missing=()
  for m in "$@"; do python3 -c "import $m" 2>/dev/null || missing+=("$m"); done
  [ ${#missing[@]} -eq 0 ] && return 0
  echo "==> installing Python modules: ${missing[*]}"
  python3 -m pip install --quiet --disable-pip-version-check "${missing[@]}"
}
