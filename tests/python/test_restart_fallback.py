"""``--restart`` from a folder whose newest checkpoint is damaged (truncated, one bit flipped) falls back to the
newest one that verifies, warns naming both, and ends bit for bit where a straight run ends; a damaged
checkpoint named explicitly still stops the run."""

from __future__ import annotations

import json
import shutil
import tomllib
from pathlib import Path

import numpy as np
import pytest

import grainflow
from grainflow.simulation.runner import checkpoints

from conftest import CASES, run_cli

PILE = CASES / "small_pile.toml"


@pytest.fixture(scope="module")
def pile(tmp_path_factory):
    """The pile cut to 6 ms with a checkpoint every 2 ms (3 checkpoints), and a straight run of it."""
    tmp = tmp_path_factory.mktemp("fallback")
    data = tomllib.loads(PILE.read_text())
    data["simulation"]["end_time"] = 0.006
    data["output"].update({"every": 0.002, "checkpoint_every": 0.002, "csv_every": 0.001})
    case = tmp / "pile.toml"
    case.write_text(grainflow.check_case(data, source=str(PILE)).to_toml())
    straight = tmp / "straight"
    r = run_cli(["run", str(case), "--out", str(straight), "--no-progress"])
    assert r.returncode == 0, r.stderr
    assert len(checkpoints(straight)) == 3
    return case, straight


def _end_state(case: Path, out: Path, tmp: Path) -> dict[str, np.ndarray]:
    sim = grainflow.Simulation(case, out=tmp)
    sim.read_checkpoint(checkpoints(out)[-1])
    assert sim.time == pytest.approx(0.006)
    return sim.particles.sorted_by_id()


def _truncate(path: Path) -> None:
    b = path.read_bytes()
    path.write_bytes(b[: len(b) * 2 // 3])


def _flip(path: Path) -> None:
    b = bytearray(path.read_bytes())
    b[len(b) // 2] ^= 0x10
    path.write_bytes(bytes(b))


def _damaged_copy(straight: Path, tmp: Path, damage, which: str, n: int = 1) -> tuple[Path, list[Path]]:
    """A copy of the straight run's folder with the ``n`` newest checkpoints damaged (``which``: the index
    file or the rank's piece file)."""
    out = tmp / f"run_{damage.__name__}_{which}_{n}"
    shutil.copytree(straight, out)
    bases = checkpoints(out)
    for base in bases[-n:]:
        f = base.with_suffix(".gfc") if which == "index" else next(base.parent.glob(base.name + ".rank*"))
        damage(f)
    return out, bases[-n:]


@pytest.mark.parametrize("which", ["index", "piece"])
@pytest.mark.parametrize("damage", [_truncate, _flip])
def test_damaged_newest_falls_back(pile, tmp_path, damage, which):
    case, straight = pile
    out, damaged = _damaged_copy(straight, tmp_path, damage, which)
    # The damaged checkpoint is refused on its own (so that the fallback is what is tested).
    with pytest.raises(RuntimeError):
        grainflow.Simulation(case, out=tmp_path / "probe").read_checkpoint(damaged[0])
    used = checkpoints(out)[-2]
    r = run_cli(["run", str(case), "--out", str(out), "--restart", "--no-progress"])
    assert r.returncode == 0, r.stderr
    assert "Traceback" not in r.stderr
    assert str(damaged[0]) in r.stderr and str(used) in r.stderr, r.stderr
    assert "damaged" in r.stderr
    warnings = json.loads((out / "run.json").read_text())["warnings"]
    assert any(str(damaged[0]) in w and str(used) in w for w in warnings), warnings
    a, b = _end_state(case, straight, tmp_path / "a"), _end_state(case, out, tmp_path / "b")
    for k in a:
        assert a[k].tobytes() == b[k].tobytes(), k
    # The rerun overwrote the damaged checkpoint with a good one.
    grainflow.Simulation(case, out=tmp_path / "probe2").read_checkpoint(damaged[0])


def test_two_damaged_fall_back_to_the_oldest(pile, tmp_path):
    case, straight = pile
    out, damaged = _damaged_copy(straight, tmp_path, _flip, "piece", n=2)
    used = checkpoints(out)[0]
    r = run_cli(["run", str(case), "--out", str(out), "--restart", "--no-progress"])
    assert r.returncode == 0, r.stderr
    for b in (*damaged, used):
        assert str(b) in r.stderr, r.stderr
    a, b = _end_state(case, straight, tmp_path / "a"), _end_state(case, out, tmp_path / "b")
    for k in a:
        assert a[k].tobytes() == b[k].tobytes(), k


def test_none_verifies_stops(pile, tmp_path):
    case, straight = pile
    out, _ = _damaged_copy(straight, tmp_path, _truncate, "index", n=3)
    r = run_cli(["run", str(case), "--out", str(out), "--restart", "--no-progress"])
    assert r.returncode == 3, r.stderr
    assert "Traceback" not in r.stderr
    assert "no checkpoint in" in r.stderr and "verifies" in r.stderr, r.stderr


def test_explicit_damaged_base_stops(pile, tmp_path):
    case, straight = pile
    out, damaged = _damaged_copy(straight, tmp_path, _truncate, "index")
    r = run_cli(["run", str(case), "--out", str(out), "--restart", str(damaged[0]), "--no-progress"])
    assert r.returncode == 3, r.stderr
    assert "Traceback" not in r.stderr
    assert "grainflow: run stopped:" in r.stderr and damaged[0].name in r.stderr, r.stderr
    assert "skipped" not in r.stderr
