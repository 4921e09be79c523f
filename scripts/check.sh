#!/usr/bin/env bash
# The project's test command — exactly what CI runs (.ci/run calls this).
#
#   formatting, clippy -D warnings, rustdoc -D warnings, every test (the GPU
#   snapshot tests on Mesa's lavapipe, again on llvmpipe's GL, and the real
#   viewer under Xvfb included),
#   the wasm32 build of casimir-core, and the browser test of the demo page in
#   headless Chromium on both the WebGL2 and the WebGPU path.
#
# Installs what a fresh Debian machine lacks (lavapipe, Xvfb, ImageMagick,
# Chromium, Slurm and munge, pandas and polars, the wasm toolchain,
# wasm-bindgen-cli, node packages).
# CASIMIR_SKIP_BROWSER=1 leaves out the web build and browser test.
set -euo pipefail
cd "$(dirname "$0")/.."
source scripts/lib.sh
export PATH="$HOME/.cargo/bin:$PATH"
export XDG_RUNTIME_DIR="${XDG_RUNTIME_DIR:-$(mktemp -d)}"
chmod 700 "$XDG_RUNTIME_DIR" 2>/dev/null || true
start=$(date +%s)
step() { echo; echo "==> [$(( $(date +%s) - start ))s] $*"; }

step "system packages"
apt_ensure mesa-vulkan-drivers libvulkan1 libegl1 libegl-mesa0 libgl1-mesa-dri xvfb imagemagick
[ "${CASIMIR_SKIP_BROWSER:-0}" = 1 ] || apt_ensure chromium

step "shell scripts parse (bash -n)"
# bench_compare.sh is not run here (it times things); a quote in its awk
# program once cut the program short unseen, so every script is parsed.
for script in scripts/*.sh .ci/run; do bash -n "$script"; done

step "cargo fmt --check"
cargo fmt --all -- --check

step "cargo clippy --all-targets -D warnings"
cargo clippy --workspace --all-targets -- -D warnings

step "cargo test (all tests, GPU snapshots on lavapipe, the viewer under Xvfb)"
WGPU_ADAPTER_NAME="${WGPU_ADAPTER_NAME:-llvmpipe}" cargo test --workspace -- --include-ignored

# Every CSV the CLI writes opens with pandas' and polars' defaults (the
# header first; the exports once put a '# ' line above it).
step "CSV and Parquet readers (pandas, polars, pyarrow)"
pip_ensure pandas polars pyarrow
python3 tests/readers/csv_readers.py target/debug/casimir
# A sweep's Parquet (--format parquet, merge --out x.parquet) read by
# pyarrow and polars as typed columns, the shards merged equal (2 s).
python3 tests/readers/parquet_readers.py target/debug/casimir

# The Python package: installed with the README's pip line into
# target/pyvenv, its tests against the CLI, the GIL, no-copy arrays, a Dask
# LocalCluster sweep and docs/python.md's session (about 2 min with the
# release build of the wheel, plus the pip downloads on a fresh machine).
step "the Python package (pip install ./crates/casimir-py, pytest)"
scripts/python.sh

# A sweep on a real cluster engine: a single-node Slurm started for the
# test, sbatch --array=0-3 --wait, the parts merged and compared with the
# one-process run (about 15 s once slurm-wlm and munge are installed).
step "a sweep as a Slurm job array (single node)"
apt_ensure slurm-wlm munge
tests/slurm/run.sh target/debug/casimir

# Every picture again on the other Mesa adapter: llvmpipe through EGL/GL
# (what WebGL2, VMs and remote desktops are like), against the same
# references. tests/backends.rs (in the run above) draws both in one process.
step "picture tests on GL (WGPU_BACKEND=gl: Mesa's llvmpipe through EGL)"
# --workspace: the features the first `cargo test --workspace` resolved, so
# its build is reused (without it wgpu, winit and egui were compiled a second
# time, for another feature set: most of this step's 17 minutes).
WGPU_BACKEND=gl WGPU_ADAPTER_NAME=llvmpipe cargo test --workspace --test snapshots --test cloud_gpu --test formulas_gpu -- --include-ignored
WGPU_BACKEND=gl WGPU_ADAPTER_NAME=llvmpipe cargo test --workspace --test cli -- --ignored

step "casimir-core with the serde feature"
cargo check -p casimir-core --features serde --quiet

step "cargo doc -D warnings"
RUSTDOCFLAGS="-D warnings" cargo doc --workspace --no-deps --quiet

if [ "${CASIMIR_SKIP_BROWSER:-0}" = 1 ]; then
  # The web build below compiles casimir-core for wasm32 as part of each
  # module; without it, the core alone.
  step "wasm32 build of casimir-core"
  build_wasm -p casimir-core
  echo "casimir-core builds for wasm32-unknown-unknown ($WASM_TARGET_DIR)"
else
  step "web build (scripts/web.sh --build-only; casimir-core for wasm32 within it)"
  scripts/web.sh --build-only
  step "browser test (headless Chromium: WebGL2 and WebGPU)"
  ensure_node_modules
  node tests/browser/test.mjs
fi

step "all checks passed"
