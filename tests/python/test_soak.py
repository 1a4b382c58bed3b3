"""Kill-and-resume soak (``tools/soak.py``): a run killed with SIGKILL at random moments, including during
checkpoint writes, and resumed with ``--restart`` each time ends bitwise equal to a straight run, and every
checkpoint it leaves behind reads. The fast tier runs 5 kills of the DEM pile; the slow tier the full soak."""

from __future__ import annotations

import importlib.util
import shutil
from pathlib import Path

import pytest

from conftest import ROOT


def _soak():
    spec = importlib.util.spec_from_file_location("grainflow_soak", ROOT / "tools" / "soak.py")
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    return mod


def _assert_ok(res: dict, kills: int) -> None:
    assert res["ok"], "\n".join(res["failures"])
    assert res["kills"] == kills
    assert res["bitwise_equal"]


def test_soak_short(tmp_path):
    res = _soak().soak_case("pile", 5, 1, seed=3, work=tmp_path, end_time=0.05)
    _assert_ok(res, 5)
    # Resumes really happened from checkpoints written before the kill (not only fresh starts).
    assert sum(e["checkpoints"] > 0 for e in res["events"]) >= 2


@pytest.mark.slow
@pytest.mark.parametrize("name", ["pile", "settling"])
def test_soak_full(tmp_path, name):
    res = _soak().soak_case(name, 30, 1, seed=1, work=tmp_path)
    _assert_ok(res, 30)
    assert res["kills_during_checkpoint_write"] >= 1


@pytest.mark.slow
def test_soak_two_ranks(tmp_path):
    if shutil.which("mpiexec") is None:
        pytest.fail("mpiexec not found: install openmpi-bin (make setup does)")
    res = _soak().soak_case("pile", 10, 2, seed=1, work=tmp_path)
    _assert_ok(res, 10)
