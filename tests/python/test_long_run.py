"""Long-run stability: resident memory does not grow with the step count, and a run closes every file it opens.

The memory measurement is tools/memory_soak.py (RSS from /proc/self/status after each chunk of steps); the
first 50 000 steps are a warm-up in which the neighbour lists, contact histories and buffers reach their size.
Measured on the 120-sphere pile (tests/cases/small_pile.toml): 0 KiB growth over 10⁶ steps; the bound below
(256 KiB, 64 pages) leaves room for the allocator's bookkeeping and still catches a leak of a few bytes per
step (4 bytes × 10⁵ steps = 400 KiB).
"""

from __future__ import annotations

import os
import sys
from pathlib import Path

import pytest

import grainflow

from conftest import CASES

sys.path.insert(0, str(Path(__file__).resolve().parents[2] / "tools"))

from memory_soak import soak  # noqa: E402

PILE = CASES / "small_pile.toml"
SETTLING = Path(__file__).resolve().parents[2] / "cases" / "settling_3mm" / "case.toml"

pytestmark = pytest.mark.skipif(not Path("/proc/self/fd").is_dir(), reason="needs Linux /proc")


def test_dem_memory_does_not_grow_over_2e5_steps():
    r = soak(PILE, steps=200_000, chunk=10_000, warmup=50_000)
    assert r["steps"][-1] == 200_000
    assert r["peak_after_warmup_kib"] <= 256, r["rss"]


@pytest.mark.slow
def test_dem_memory_does_not_grow_over_1e6_steps():
    r = soak(PILE, steps=1_000_000, chunk=50_000, warmup=50_000)
    assert r["peak_after_warmup_kib"] <= 256, r["rss"]


@pytest.mark.slow
def test_coupled_memory_does_not_grow_over_2e5_steps():
    """4000 coupling intervals of the settling sphere (hypre set-up and solves in each)."""
    r = soak(SETTLING, steps=200_000, chunk=10_000, warmup=10_000)
    assert r["peak_after_warmup_kib"] <= 512, r["rss"]


def _open_files() -> set[str]:
    fds = set()
    for fd in os.listdir("/proc/self/fd"):
        try:
            fds.add(os.readlink(f"/proc/self/fd/{fd}"))
        except OSError:
            pass  # the descriptor of the listing itself, closed by now
    return fds


@pytest.mark.parametrize("case,end", [(PILE, 0.02), (SETTLING, 0.01)], ids=["dem", "coupled"])
def test_a_run_closes_its_files(tmp_path, case, end):
    """particles.pvd, .pvtu/.vtu pieces, fluid output, timeseries.csv, checkpoints, run.json: every descriptor
    the run opened is closed when it returns (a first run lets MPI and the engine open what they keep)."""
    data = grainflow.load_case(case).to_dict()
    data["output"].update({"every": end / 4, "csv_every": end / 20, "checkpoint_every": end / 2})
    if data["cfd"].get("enabled"):
        data["output"]["fluid"] = True
    c = grainflow.check_case(data, source=str(case))
    grainflow.run(c, out=tmp_path / "warm", end_time=end / 4)
    before = _open_files()
    res = grainflow.run(c, out=tmp_path / "run", end_time=end)
    after = _open_files()
    assert len(list((tmp_path / "run").rglob("*.gfc"))) >= 4  # it did write checkpoints and output
    assert len(list((tmp_path / "run").glob("particles_*.pvtu"))) == 5
    leaked = {f for f in after - before if str(tmp_path) in f}
    assert not leaked, leaked
    assert len(after) <= len(before), sorted(after - before)
    assert res.steps > 0
