"""Every function against the CLI's output for the same setting, to the last
bit: the CLI prints each number as Rust's shortest round-trip text, so a
parsed float equals the core's double exactly."""

import numpy as np
import pytest

import casimir
from conftest import cli_csv, run_cli

RIGID = [
    # (Python kwargs of System.rigid_body, simulate kwargs, CLI flags)
    ({}, {"t_end": 200}, ["--t-end", "200"]),
    (
        {"case": "III", "m0": 0.6, "inertia": (3, 2, 1)},
        {"t_end": 50, "integrator": "dop853", "rtol": 1e-10, "every": 0.5},
        ["--case", "III", "--m0", "0.6", "--inertia", "3,2,1", "--t-end", "50",
         "--integrator", "dop853", "--rtol", "1e-10", "--every", "0.5"],
    ),
    (
        {"case": "II", "gain": 0.5},
        {"t_end": 20, "integrator": "rk4", "dt": 0.05, "x0": (0.3, -0.2, 0.1)},
        ["--case", "II", "--gain", "0.5", "--t-end", "20", "--integrator", "rk4",
         "--dt", "0.05", "--x0=0.3,-0.2,0.1"],
    ),
    (
        {"case": "free"},
        {"t_end": 30, "integrator": "dg", "dt": 0.5, "samples": [0, 1.5, 30]},
        ["--case", "free", "--t-end", "30", "--integrator", "dg", "--dt", "0.5",
         "--samples", "0,1.5,30"],
    ),
]


def assert_same(run, header, rows):
    cols = run.columns()
    assert list(cols) == header, "the columns are the CLI's, in its order"
    assert len(run) == len(rows) > 0
    for j, name in enumerate(header):
        cli = np.array([float(r[j]) for r in rows])
        ours = np.asarray(cols[name])
        # Bit for bit: compare the 64-bit patterns.
        assert np.array_equal(ours.view(np.uint64), cli.view(np.uint64)), name


@pytest.mark.parametrize("body, sim, flags", RIGID)
def test_rigid_body_runs_are_the_clis(body, sim, flags):
    system = casimir.System.rigid_body(**body)
    header, rows = cli_csv("simulate", *flags)
    assert_same(casimir.simulate(system, **sim), header, rows)


def test_typed_run_is_the_clis():
    h, k = "x^2/2 + y^2 + z^2/2*(1 + a*z)", "(x^2 + y^2 + z^2)/2"
    system = casimir.System.typed(hamiltonian=h, casimir=k, params=[("a", 0.3)])
    header, rows = cli_csv(
        "simulate", "--hamiltonian", h, "--casimir", k, "--param", "a=0.3",
        "--t-end", "40", "--x0=0.4,0.1,0.3",
    )
    assert_same(casimir.simulate(system, x0=(0.4, 0.1, 0.3), t_end=40), header, rows)


@pytest.mark.parametrize("preset", ["heavy-top", "so4"])
def test_poisson_runs_are_the_clis(preset):
    system = casimir.System.preset(preset)
    header, rows = cli_csv("simulate", "--preset", preset, "--t-end", "30")
    assert_same(casimir.simulate(system, t_end=30), header, rows)


def test_rigid_body_fates_are_the_clis():
    system = casimir.System.rigid_body(case="III", m0=0.6)
    header, rows = cli_csv("fate", "--case", "III", "--m0", "0.6", "--n", "300", "--t-max", "400")
    fates = casimir.fate(system, n=300, t_max=400)
    assert len(fates) == len(rows)
    f, t = header.index("fate"), header.index("t_settle")
    assert fates.labels == [r[f] for r in rows]
    cli_t = np.array([float(r[t]) if r[t] not in ("", "-1") else np.nan for r in rows])
    assert np.array_equal(fates.t_settle, cli_t, equal_nan=True)
    x = [header.index(c) for c in ("x1", "x2", "x3")]
    cli_x = np.array([[float(r[j]) for j in x] for r in rows])
    assert np.array_equal(fates.starts, cli_x)
    assert abs(sum(fates.fractions.values()) - 1) < 1e-12
    assert [fates.legend[c] for c in fates.codes] == fates.labels


def test_typed_grid_fates_are_the_clis():
    h, k = "x^2/2 + y^2/3 + z^2/4", "(x^2 + y^2 + z^2)/2"
    system = casimir.System.typed(hamiltonian=h, casimir=k)
    header, rows = cli_csv(
        "fate", "--hamiltonian", h, "--casimir", k, "--grid", "8x16", "--t-max", "300"
    )
    fates = casimir.fate(system, grid=(8, 16), t_max=300)
    f = header.index("fate")
    assert fates.labels == [r[f] for r in rows]
    assert fates.grid == (8, 16)


def test_poisson_fates_are_the_clis():
    system = casimir.System.preset("heavy-top")
    header, rows = cli_csv("fate", "--preset", "heavy-top", "--n", "24", "--t-max", "300")
    fates = casimir.fate(system, n=24, t_max=300)
    f = header.index("fate")
    assert fates.labels == [r[f] for r in rows]
    e = [header.index("e_" + v) for v in system.names]
    for k, row in enumerate(rows):
        label = row[f]
        if label.startswith("eq"):
            c = fates.criticals[int(label[2:]) - 1]["x"]
            assert np.array_equal(c, np.array([float(row[j]) for j in e]))


def test_sweep_is_the_clis():
    system = casimir.System.rigid_body(case="III", m0=0.5)
    header, rows = cli_csv(
        "sweep", "--case", "III", "--m0", "0.5", "--param", "m0=0.3:0.7:3", "--n", "200", "--t-max", "300"
    )
    ours = casimir.sweep(system, "m0=0.3:0.7:3", n=200, t_max=300)
    assert len(ours) == len(rows)
    for r, cli in zip(ours, rows):
        row = dict(zip(header, cli))
        assert r["fate"] == row["fate"]
        assert r["count"] == int(row["count"])
        assert r["fraction"] == float(row["fraction"])
        assert r["m0"] == float(row["m0"])
        assert r["key"] == row["sweep"], "the same sweep key as the CLI's"


def test_checks_are_the_clis():
    h, k = "x^2/2 + y^2/3 + z^2/4", "(x^2 + y^2 + z^2)/2"
    system = casimir.System.typed(hamiltonian=h, casimir=k)
    _, out, _ = run_cli("check", "--hamiltonian", h, "--casimir", k, "--x0=-0.1,0.2,0.175")
    checks = system.check()
    assert checks and all(c["passed"] for c in checks)
    for c in checks:
        assert c["claim"] in out and c["measured"] in out, c["claim"]
    heavy = casimir.System.preset("heavy-top").check()
    assert heavy and all(c["passed"] for c in heavy)


def test_criticals_of_the_rigid_body_are_exact():
    body = casimir.System.rigid_body()  # case I: the minor axis (I3 = 1) attracts
    h = body.energy(body.x0)
    crit = body.criticals()
    stable = [c for c in crit if c["stability"] == "asymptotically stable"]
    assert len(crit) == 6 and len(stable) == 2
    for c in stable:
        assert c["x"][0] == 0 and c["x"][1] == 0
        assert abs(abs(c["x"][2]) - np.sqrt(2 * 1.0 * h)) < 1e-15
    major = casimir.System.rigid_body(case="II").criticals()
    assert {tuple(np.abs(c["x"]).round(12)) for c in major if c["stability"] == "asymptotically stable"} == {
        (round(np.sqrt(2 * 4.0 * h), 12), 0.0, 0.0)
    }


def test_certified_neighbourhoods_are_the_clis():
    import re

    system = casimir.System.rigid_body(case="I")
    _, _, err = run_cli("fate", "--n", "400", "--t-max", "3000")
    fates = casimir.fate(system, n=400, t_max=3000)
    hoods = {c["fate"]: c for c in fates.certified}
    assert sorted(hoods) == ["+3", "-3"], "case I certifies the minor axis ends"
    for label, c in hoods.items():
        line = next(l for l in err.splitlines() if f"Theorem 3.4 {label}:" in l)
        bound = float(re.search(r"certified L < ([0-9.e-]+)", line).group(1))
        share = float(re.search(r"([0-9.]+) % of the level", line).group(1))
        assert f"{c['lyapunov_bound']:.6}"[:6] == f"{bound:.6}"[:6], (c, line)
        assert abs(100 * c["share"] - share) <= 0.05, (c, line)
        inside = int(c["inside"].sum())
        assert inside > 0 and f"{inside} starts inside, all end there" in line, line
        assert c["ending_elsewhere"] == 0
        assert all(fates.labels[i] == label for i in np.flatnonzero(c["inside"]))


def test_a_typed_level_is_certified_too():
    system = casimir.System.typed(hamiltonian="x^2/2 + y^2/3 + z^2/4", casimir="(x^2 + y^2 + z^2)/2")
    fates = casimir.fate(system, grid=(16, 32), t_max=400)
    assert fates.certified, "the attracting equilibria of a typed level have neighbourhoods"
    for c in fates.certified:
        assert c["fate"].startswith("eq") and 0 < c["share"] < 1
        assert c["ending_elsewhere"] == 0, c


def test_a_slice_of_the_heavy_top_is_the_clis():
    system = casimir.System.preset("heavy-top")
    header, rows = cli_csv(
        "fate", "--preset", "heavy-top", "--grid", "8x8", "--slice", "m1,g3", "--t-max", "400"
    )
    fates = casimir.fate(system, grid=(8, 8), slice=("m1", "g3"), t_max=400)
    f = header.index("fate")
    assert fates.labels == [r[f] for r in rows]
    assert {"eq1", "eq2"} <= set(fates.labels), "both Staude rotations' basins"
    x = [header.index(v) for v in system.names]
    assert np.array_equal(fates.starts, np.array([[float(r[j]) for j in x] for r in rows]))


def test_a_preset_parameter_sweep_is_the_clis():
    rotor = casimir.System.preset("rotor")
    header, rows = cli_csv(
        "sweep", "--preset", "rotor", "--param", "k=0.1:0.9:5", "--n", "24", "--t-max", "400"
    )
    ours = casimir.sweep(rotor, "k=0.1:0.9:5", n=24, t_max=400)
    assert [(r["k"], r["fate"], r["count"]) for r in ours] == [
        (float(row[0]), row[1], int(row[2])) for row in rows
    ]
    assert {r["key"] for r in ours} == {rows[0][header.index("sweep")]}
    assert [r["fate"] for r in ours][:3] == ["A1", "A1", "A2"], "matched across k = 1/3"
