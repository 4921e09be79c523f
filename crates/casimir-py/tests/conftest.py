"""Shared helpers: the CLI the package is compared against.

`CASIMIR_CLI` names the binary; by default the repository's debug build
(`cargo build` makes it; scripts/check.sh runs these tests after it).
"""

import csv
import io
import os
import pathlib
import subprocess

import pytest

ROOT = pathlib.Path(__file__).resolve().parents[3]


def cli_path():
    path = pathlib.Path(os.environ.get("CASIMIR_CLI", ROOT / "target" / "debug" / "casimir"))
    if not path.exists():
        pytest.skip(f"no casimir CLI at {path}: run `cargo build` or set CASIMIR_CLI")
    return path


def run_cli(*args, check=True):
    """Runs the CLI; returns (returncode, stdout, stderr)."""
    done = subprocess.run(
        [str(cli_path()), *args], capture_output=True, text=True, timeout=600
    )
    if check and done.returncode != 0:
        raise AssertionError(f"casimir {' '.join(args)} failed: {done.stderr}")
    return done.returncode, done.stdout, done.stderr


def cli_csv(*args):
    """The CLI's CSV as (header, rows of floats as parsed from the text)."""
    _, out, _ = run_cli(*args)
    reader = csv.reader(io.StringIO(out))
    header = next(reader)
    return header, [row for row in reader]
