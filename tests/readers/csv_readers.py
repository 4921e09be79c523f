"""Every CSV casimir writes opens with pandas' and polars' defaults.

Run by scripts/check.sh as `python3 tests/readers/csv_readers.py BINARY`. For
each command that writes CSV (simulate on the rigid body, at --rate as the
viewer's and the page's exports sample it, on a typed system and on R^n;
fate --n and fate --grid), the file is read with `pandas.read_csv(path)` and
`polars.read_csv(path)` and nothing else: the columns must be the header the
command prints, every row must be there, and the numeric columns must come
back as numbers. A `# comment` line before the header (what the exports
once wrote) fails all three, as the self-check at the end shows.
"""

import subprocess
import sys
import tempfile
from pathlib import Path

import pandas
import polars

BINARY = sys.argv[1]

CASES = {
    "simulate": ["simulate", "--t-end", "5"],
    "simulate --rate 20 (the exports' sampling)": ["simulate", "--t-end", "3", "--rate", "20"],
    "simulate --rate steps": ["simulate", "--t-end", "3", "--rate", "steps"],
    "simulate, a typed system": [
        "simulate", "--hamiltonian", "x^2/2 + z", "--casimir", "(y^2 + z^2)/2",
        "--x0=0.6,0.3,0.1", "--t-end", "5",
    ],
    "simulate, the heavy top on R^6": ["simulate", "--preset", "heavy-top", "--t-end", "5"],
    "simulate --integrator dg": ["simulate", "--integrator", "dg", "--dt", "0.5", "--t-end", "5"],
    "fate --n": ["fate", "--n", "50", "--t-max", "50"],
    "fate --grid": ["fate", "--grid", "4x8", "--t-max", "50"],
}


def check(name, path, header, rows):
    """The problems pandas and polars have with the file at `path`."""
    problems = []
    frame = pandas.read_csv(path)
    if list(frame.columns) != header:
        problems.append(f"pandas columns {list(frame.columns)[:4]}... not {header[:4]}...")
    if len(frame) != rows:
        problems.append(f"pandas reads {len(frame)} rows, not {rows}")
    if "t" in frame.columns and frame["t"].dtype.kind not in "if":
        problems.append(f"pandas reads t as {frame['t'].dtype}")
    try:
        pl = polars.read_csv(path)
    except polars.exceptions.PolarsError as e:
        problems.append(f"polars refuses it: {str(e).splitlines()[0]}")
        return problems
    if pl.columns != header:
        problems.append(f"polars columns {pl.columns[:4]}... not {header[:4]}...")
    if pl.height != rows:
        problems.append(f"polars reads {pl.height} rows, not {rows}")
    if "t" in pl.columns and not pl["t"].dtype.is_numeric():
        problems.append(f"polars reads t as {pl['t'].dtype}")
    return problems


def main():
    failed = 0
    with tempfile.TemporaryDirectory() as tmp:
        for name, args in CASES.items():
            out = subprocess.run([BINARY, *args], capture_output=True, text=True, check=True)
            lines = out.stdout.splitlines()
            header, rows = lines[0].split(","), len(lines) - 1
            path = Path(tmp) / "out.csv"
            path.write_text(out.stdout)
            problems = check(name, path, header, rows)
            print(f"{'ok' if not problems else 'FAIL'}  {name}: {rows} rows, {len(header)} columns")
            for p in problems:
                print(f"      {p}")
            failed += bool(problems)
        # The check fails on the old layout: a comment line before the header.
        out = subprocess.run([BINARY, *CASES["simulate"]], capture_output=True, text=True, check=True)
        lines = out.stdout.splitlines()
        path = Path(tmp) / "commented.csv"
        path.write_text("# casimir: sampled at 1 row per time unit, t = 0 to 5\n" + out.stdout)
        planted = check("commented", path, lines[0].split(","), len(lines) - 1)
        print(f"{'ok' if planted else 'FAIL'}  a '# ' line before the header is caught: {planted[:1]}")
        failed += not planted
    sys.exit(1 if failed else 0)


if __name__ == "__main__":
    main()
