#!/usr/bin/env bash
# The Python package's tests: a virtual environment in target/pyvenv with
# pytest, pandas, Dask and matplotlib, the package installed from the clone
# with the README's line (`pip install ./crates/casimir-py`, a release build
# through maturin), then pytest against the CLI at target/debug/casimir.
#
#   scripts/python.sh            # install and test
#   scripts/python.sh --bench    # also print the two-thread speed-up
set -euo pipefail
cd "$(dirname "$0")/.."

venv=target/pyvenv
if [ ! -x "$venv/bin/python" ]; then
  echo "==> a virtual environment for the Python tests ($venv)"
  python3 -m venv "$venv" 2>/dev/null || {
    # Debian splits venv out of python3.
    . scripts/lib.sh
    apt_ensure python3-venv
    python3 -m venv "$venv"
  }
fi
py="$venv/bin/python"
"$py" -m pip install --quiet --disable-pip-version-check --upgrade pip
"$py" -m pip install --quiet --disable-pip-version-check \
  pytest numpy pandas "dask[distributed]" matplotlib
echo "==> pip install ./crates/casimir-py"
"$py" -m pip install --quiet --disable-pip-version-check --force-reinstall --no-deps ./crates/casimir-py
"$py" -c "import casimir; r = casimir.simulate(casimir.System.rigid_body(), t_end=200); print('end state', r.x[-1])"
[ -x target/debug/casimir ] || cargo build --quiet
CASIMIR_CLI="$PWD/target/debug/casimir" "$py" -m pytest -q crates/casimir-py/tests
if [ "${1:-}" = "--bench" ]; then
  "$py" scripts/bench_python.py
fi
