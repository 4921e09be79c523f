"""A sweep's shards mapped on a Dask LocalCluster of two worker processes:
the merged rows equal one process's."""

import pytest

import casimir

distributed = pytest.importorskip("dask.distributed")


def test_sweep_on_a_local_cluster_equals_one_process():
    system = casimir.System.rigid_body(case="III", m0=0.5)
    kwargs = {"n": 300, "t_max": 300, "threads": 1}
    whole = casimir.sweep(system, "m0=0.2:0.8:5", **kwargs)
    with distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=True) as cluster:
        with distributed.Client(cluster) as client:
            merged = casimir.sweep_on(client, system, "m0=0.2:0.8:5", shards=3, **kwargs)
    assert merged == sorted(whole, key=lambda r: (r["index"], r["fate"]))
    assert len({r["index"] for r in merged}) == 5
    for index in range(5):
        total = sum(r["fraction"] for r in merged if r["index"] == index)
        assert abs(total - 1) < 1e-12


def test_merge_refuses_doubled_values_and_other_sweeps():
    system = casimir.System.rigid_body(case="III", m0=0.5)
    a = casimir.sweep(system, "m0=0.2:0.8:3", n=20, t_max=20, shard=(0, 2))
    b = casimir.sweep(system, "m0=0.2:0.8:3", n=20, t_max=20, shard=(1, 2))
    other = casimir.sweep(system, "m0=0.2:0.9:3", n=20, t_max=20, shard=(1, 2))
    assert len(casimir.merge([a, b])) == len(a) + len(b)
    with pytest.raises(ValueError, match="value 0 is in part 0 and in part 1"):
        casimir.merge([a, a])
    with pytest.raises(ValueError, match="different sweeps"):
        casimir.merge([a, other])
