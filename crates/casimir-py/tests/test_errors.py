"""Bad arguments raise ValueError with the CLI's message (the argument named
as the flag is named); a failed step raises casimir.StepError carrying the
samples up to it."""

import math

import numpy as np
import pytest

import casimir
from conftest import run_cli


def cli_message(*args):
    code, _, err = run_cli(*args, check=False)
    assert code == 2, err
    return err.strip().splitlines()[-1]


@pytest.mark.parametrize(
    "kwargs, flags, argument",
    [
        ({"inertia": (4, -1, 1)}, ["--inertia", "4,-1,1"], "inertia"),
        ({"inertia": (4, math.nan, 1)}, ["--inertia", "4,NaN,1"], "inertia"),
        ({"case": "IV"}, ["--case", "IV"], "case"),
        ({"case": "III"}, ["--case", "III"], "m0"),
    ],
)
def test_bad_rigid_bodies_say_what_the_cli_says(kwargs, flags, argument):
    with pytest.raises(ValueError) as e:
        casimir.System.rigid_body(**kwargs)
    text = str(e.value)
    assert text.startswith(argument + ": "), text
    cli = cli_message("simulate", "--t-end", "1", *flags)
    # The CLI says `--flag: message` or `invalid value … for '--flag': message`;
    # the words after the argument's name are the same where the core words them.
    assert "--" + argument in cli, cli


def test_bad_inertia_message_is_the_cores_words():
    with pytest.raises(ValueError) as e:
        casimir.System.rigid_body(inertia=(1, 1, 0))
    cli = cli_message("simulate", "--t-end", "1", "--inertia", "1,1,0")
    assert str(e.value).split(": ", 1)[1] in cli


@pytest.mark.parametrize(
    "kwargs, argument",
    [
        ({"integrator": "euler"}, "integrator"),
        ({"rtol": -1.0}, "rtol"),
        ({"t_end": -1.0}, "t_end"),
        ({"samples": [0, 500]}, "samples"),
        ({"every": 0.0}, "every"),
        ({"rate": 0}, "rate"),
        ({"x0": (1.0, 2.0)}, "x0"),
        ({"x0": (1.0, math.inf, 0.0)}, "x0"),
        ({"integrator": "rk4", "dt": 1e-9, "t_end": 100.0}, "dt"),
    ],
)
def test_bad_run_arguments_name_themselves(kwargs, argument):
    with pytest.raises(ValueError) as e:
        casimir.simulate(casimir.System.rigid_body(), **kwargs)
    assert str(e.value).startswith(argument + ": "), str(e.value)


def test_bad_formulas_and_presets():
    with pytest.raises(ValueError, match="^hamiltonian/casimir/phi: "):
        casimir.System.typed(hamiltonian="x^2 +", casimir="x")
    with pytest.raises(ValueError, match="^preset: .*heavy-top"):
        casimir.System.preset("heavy-bottom")
    with pytest.raises(ValueError, match="^algebra: "):
        casimir.System.algebra("so7", hamiltonian="a", casimir="b")
    with pytest.raises(ValueError, match="^x0: .*no start of its own"):
        casimir.simulate(
            casimir.System.algebra("so3", hamiltonian="x^2/2 + y^2/4 + z^2/6", casimir="x^2+y^2+z^2")
        )
    with pytest.raises(ValueError, match="^device: "):
        casimir.fate(casimir.System.rigid_body(), n=10, device="gpu")
    with pytest.raises(ValueError, match="^slice: "):
        casimir.fate(casimir.System.preset("heavy-top"), grid=(4, 4), slice=("m1", "q"))
    with pytest.raises(ValueError, match="^shard: "):
        casimir.sweep(casimir.System.rigid_body(case="III", m0=0.5), "m0=0.3:0.7:3", n=10, shard=(3, 2))
    with pytest.raises(ValueError, match="^param: "):
        casimir.sweep(casimir.System.rigid_body(), "m0=0.3:0.7:1", n=10)
    with pytest.raises(ValueError, match="^param: .*not a parameter"):
        casimir.sweep(casimir.System.preset("rotor"), "q=0.1:0.9:3", n=10)


def test_a_blown_up_step_raises_step_error_with_the_samples_before_it():
    body = casimir.System.rigid_body(case="I", gain=50.0)
    with pytest.raises(casimir.StepError) as e:
        casimir.simulate(body, x0=(3.0, 4.0, 5.0), integrator="rk4", dt=2.0, t_end=100)
    message = str(e.value)
    assert message.startswith("integration stopped: ") and "reduce --dt" in message
    run = e.value.trajectory
    assert isinstance(run, casimir.Trajectory)
    assert 0 < len(run) < 101, "the samples up to the failed step, not the whole run"
    assert np.all(np.isfinite(run.x))
    _, _, err = run_cli(
        "simulate", "--gain", "50", "--x0=3,4,5", "--integrator", "rk4", "--dt", "2",
        "--t-end", "100", check=False,
    )
    assert message in err, "the CLI's words"
