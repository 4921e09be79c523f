"""casimir: dissipated Hamilton–Poisson systems (Birtea & Comănescu) from Python.

The core is casimir's Rust simulation core; this package hands its results
over as numpy arrays without a copy and releases the GIL while it integrates.

    import casimir
    body = casimir.System.rigid_body(inertia=(4, 1.5, 1), case="I")
    run = casimir.simulate(body, t_end=200)
    run.x[-1]                 # the end state, as `casimir simulate` prints it
    casimir.fate(body, n=2000).fractions

See docs/python.md in the repository for a worked session and the mapping
from the CLI's flags to the arguments here.
"""

from ._casimir import (
    Fates,
    StepError,
    System,
    Trajectory,
    __version__,
    fate,
    simulate,
    sweep,
    sweep_values,
)

__all__ = [
    "Fates",
    "StepError",
    "System",
    "Trajectory",
    "__version__",
    "fate",
    "merge",
    "simulate",
    "sweep",
    "sweep_on",
    "sweep_values",
]


def merge(parts):
    """Joins the rows of a sweep's shards (lists of dicts from `sweep(...,
    shard=(i, n))`) in the order of the values, as `casimir merge` does.

    Refuses parts of different sweeps (their `key`s differ) and a value that
    two parts both hold, naming it.
    """
    rows = [row for part in parts for row in part]
    keys = sorted({row["key"] for row in rows})
    if len(keys) > 1:
        raise ValueError("parts: rows of different sweeps (keys %s)" % ", ".join(keys))
    seen = {}
    for i, part in enumerate(parts):
        for index in {row["index"] for row in part}:
            if index in seen and seen[index] != i:
                raise ValueError(
                    "parts: value %d is in part %d and in part %d" % (index, seen[index], i)
                )
            seen[index] = i
    return sorted(rows, key=lambda row: (row["index"], row["fate"]))


def sweep_on(client, system, param, shards, **kwargs):
    """Runs `sweep(system, param, shard=(i, shards), **kwargs)` for every
    shard on a Dask `client` (a `dask.distributed.Client` of a LocalCluster,
    a `dask_jobqueue.SLURMCluster`, …) and merges the rows.

    Each task is one shard; the system travels to the workers pickled (as
    its constructor and arguments). The merged rows equal one process's
    `sweep(system, param, **kwargs)` row for row.
    """
    if shards < 1:
        raise ValueError("shards: %d; give at least 1" % shards)
    futures = [
        client.submit(sweep, system, param, shard=(i, shards), pure=False, **kwargs)
        for i in range(shards)
    ]
    return merge(client.gather(futures))
