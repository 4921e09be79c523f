"""A sweep's Parquet opens with pyarrow and polars as typed columns.

Run by scripts/check.sh as `python3 tests/readers/parquet_readers.py BINARY`.
The sweep is written whole and as three shards (`--format parquet`); each
shard's file holds one row group; the merged Parquet equals the whole run's
table (pyarrow's `Table.equals`) and the CSV run's rows; the types are
double, string and int64 as the columns say, `median_t_settle` and `error`
nullable; every value's fractions add up to 1. The self-check at the end
feeds the check a table with a column dropped and one with a wrong type:
both must fail.
"""

import subprocess
import sys
import tempfile
from pathlib import Path

import polars
import pyarrow as pa
import pyarrow.parquet as pq

BINARY = sys.argv[1]
SWEEP = ["sweep", "--case", "III", "--param", "m0=0.1:0.9:5", "--grid", "8x16", "--t-max", "1500"]
TYPES = {
    "m0": pa.float64(), "fate": pa.string(), "count": pa.int64(), "fraction": pa.float64(),
    "certified": pa.float64(), "median_t_settle": pa.float64(), "error": pa.string(),
    "index": pa.int64(), "shard": pa.string(), "sweep": pa.string(),
}


def run(args, out=None):
    done = subprocess.run([BINARY, *args], capture_output=True, check=True)
    if out is not None:
        Path(out).write_bytes(done.stdout)
    return done.stdout


def problems(table):
    found = []
    names = [f.name for f in table.schema]
    if names != list(TYPES):
        return [f"columns {names}"]
    for field in table.schema:
        if field.type != TYPES[field.name]:
            found.append(f"{field.name} is {field.type}, not {TYPES[field.name]}")
    nullable = {f.name for f in table.schema if f.nullable}
    if not {"median_t_settle", "error"} <= nullable:
        found.append("median_t_settle and error must be nullable")
    totals = {}
    for i, f in zip(table.column("index").to_pylist(), table.column("fraction").to_pylist()):
        totals[i] = totals.get(i, 0.0) + f
    found += [f"value {i}: fractions add up to {t}" for i, t in totals.items() if abs(t - 1) > 1e-12]
    return found


def main():
    with tempfile.TemporaryDirectory() as d:
        d = Path(d)
        run([*SWEEP, "--format", "parquet"], d / "whole.parquet")
        parts = []
        for i in range(3):
            p = d / f"part-{i}.parquet"
            run([*SWEEP, "--shard", f"{i}/3", "--format", "parquet"], p)
            assert pq.ParquetFile(p).metadata.num_row_groups == 1, "one row group per shard"
            parts.append(str(p))
        run(["merge", *parts, "--out", str(d / "merged.parquet")])
        whole = pq.read_table(d / "whole.parquet")
        merged = pq.read_table(d / "merged.parquet")
        assert problems(whole) == [], problems(whole)
        assert merged.equals(whole), "the merged shards are the one-process table"
        csv = polars.read_csv(run(SWEEP))
        frame = polars.read_parquet(d / "whole.parquet")
        assert frame.equals(csv), "the Parquet holds the CSV's rows"
        # Self-check: a dropped column and a wrong type are caught.
        assert problems(whole.drop_columns(["certified"])), "a dropped column passes"
        wrong = whole.set_column(2, "count", whole.column("count").cast(pa.float64()))
        assert problems(wrong), "a float count passes"
    print(f"parquet readers: {len(whole)} rows read by pyarrow and polars, shards merged equal")


if __name__ == "__main__":
    main()
