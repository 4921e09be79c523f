"""docs/python.md's session runs as written: its ```python blocks, in order,
in one namespace (in a scratch directory, for the figure it saves)."""

import pathlib
import re

import pytest

from conftest import ROOT

DOC = ROOT / "docs" / "python.md"


def blocks():
    return re.findall(r"```python\n(.*?)```", DOC.read_text(), flags=re.S)


def test_the_session_has_the_promised_parts():
    text = "".join(blocks())
    for part in ("simulate", "to_pandas", "savefig", "check()", "heavy-top", "sweep_on", "StepError"):
        assert part in text, part


def test_the_session_runs_as_written(tmp_path, monkeypatch, capsys):
    pytest.importorskip("pandas")
    pytest.importorskip("matplotlib")
    pytest.importorskip("dask.distributed")
    monkeypatch.chdir(tmp_path)
    namespace = {}
    for code in blocks():
        exec(compile(code, str(DOC), "exec"), namespace)
    out = capsys.readouterr().out
    assert (tmp_path / "case-i.png").stat().st_size > 1000
    assert "inertia: I2 = -1 must be positive" in out
    assert "integration stopped" in out
    fractions = namespace["fates"].fractions
    assert abs(sum(fractions.values()) - 1) < 1e-12
    run = namespace["run"]
    assert abs(abs(run.x[-1][2]) - float(namespace["np"].sqrt(2 * run.H[0]))) < 1e-3
