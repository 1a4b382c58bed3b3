"""Coupled CFD-DEM on 2 MPI ranks stacked in z equals 1 rank (target: 1 rank and 2 ranks stacked in z give
the same v_s(z)).

The 3 mm sphere of cases/settling_3mm is released 1 cm above the cut between the two ranks' blocks and falls
through it: the fluid solves (hypre) and the particle's migration, ghost copies and deposition then involve
both ranks. The void fraction deposition is bitwise independent of the split; the hypre inner products and the
pressure's null-space projection sum over the ranks in another order, so the two runs agree to round-off
growth, not bitwise: 1e-9 relative in v_z (the settling velocity changes by 1e-3 relative between two outputs,
so a real difference in the coupling — a lost interval of drag, a stale α_f at the cut — shows many orders of
magnitude above this).
"""

from __future__ import annotations

import tomllib
from pathlib import Path

import numpy as np
import pytest

import grainflow
from grainflow.report import read_timeseries

from conftest import run_cli

ROOT = Path(__file__).resolve().parents[2]
SETTLING = ROOT / "cases" / "settling_3mm" / "case.toml"


def _stacked_case(tmp_path: Path, virtual_mass: bool = False) -> Path:
    data = tomllib.loads(SETTLING.read_text())
    data["domain"]["blocks"] = [1, 1, 2]
    if virtual_mass:  # the added mass's reaction uses each particle's v_couple, which must migrate with it
        data["coupling"]["forces"] = ["drag", "pressure_gradient", "viscous", "buoyancy", "virtual_mass"]
        data["coupling"]["virtual_mass_coefficient"] = 0.5
    data["simulation"]["end_time"] = 0.08
    data["output"]["csv_every"] = 0.0005
    data["output"]["every"] = 0.08
    case = grainflow.check_case(data, source=str(SETTLING))
    cells = case["domain"]["cells"][2]
    z_cut = case["domain"]["lo"][2] + (cells // 2) * (case["domain"]["hi"][2] - case["domain"]["lo"][2]) / cells
    sphere = tmp_path / "sphere.csv"
    sphere.write_text(f"x,y,z,radius\n0.0,0.0,{z_cut + 0.01!r},0.0015\n")
    d = case.to_dict()
    d["insert"][0]["file"] = str(sphere)
    path = tmp_path / "stacked.toml"
    path.write_text(grainflow.check_case(d, source=str(SETTLING)).to_toml())
    return path


@pytest.mark.parametrize("virtual_mass", [False, True])
def test_two_ranks_stacked_in_z_match_one_rank(tmp_path, virtual_mass):
    """With virtual mass the fluid also gets the added mass's reaction m_add (v − v_couple)/Δt_c; a v_couple lost
    in the migration through the cut would hand the fluid m_add v/Δt_c at once, far above the tolerance."""
    case = _stacked_case(tmp_path, virtual_mass)
    one = run_cli(["run", str(case), "--out", str(tmp_path / "np1"), "--no-progress"])
    assert one.returncode == 0, one.stderr
    two = run_cli(["run", str(case), "--out", str(tmp_path / "np2"), "--no-progress"], ranks=2)
    assert two.returncode == 0, two.stderr
    a, b = read_timeseries(tmp_path / "np1" / "timeseries.csv"), read_timeseries(tmp_path / "np2" / "timeseries.csv")
    assert np.array_equal(a["time"], b["time"]) and a["time"][-1] == pytest.approx(0.08)
    # v_z from the translational energy of the one sphere (m = ρ_p π d³/6), the whole history.
    m = 2500.0 * np.pi * 0.003**3 / 6
    va, vb = np.sqrt(2 * a["ke_translational"] / m), np.sqrt(2 * b["ke_translational"] / m)
    assert va[-1] > 0.2  # it fell through the cut at close to its terminal velocity (0.31 m/s)
    assert np.max(np.abs(va - vb) / np.maximum(va, 1e-3)) < 1e-9


def _cloud_case(tmp_path: Path, load_balance_every: int, virtual_mass: bool = False) -> Path:
    """64 spheres of cases/settling_3mm in a 4 x 4 x 4 lattice (7 mm apart) in the upper half of the column, cut
    into 8 blocks along z (4 a rank on 2 ranks): the particles' work (DEM, coupling) pulls the cuts towards the cloud
    at the first re-balancing, and they follow it down as it settles; by t = 0.1 s the cut between the two ranks
    has moved too."""
    data = tomllib.loads(SETTLING.read_text())
    data["domain"]["blocks"] = [1, 1, 8]
    data["domain"]["load_balance_every"] = load_balance_every
    if virtual_mass:  # the last interval's cell velocity (for Du/Dt) must move with the blocks too
        data["coupling"]["forces"] = ["drag", "pressure_gradient", "viscous", "buoyancy", "virtual_mass"]
        data["coupling"]["virtual_mass_coefficient"] = 0.5
    data["simulation"]["end_time"] = 0.12
    data["output"]["csv_every"] = 0.001
    data["output"]["every"] = 0.04
    s = 0.007
    rows = ["x,y,z,radius"] + [f"{(i - 1.5) * s!r},{(j - 1.5) * s!r},{0.12 + k * s!r},0.0015"
                               for i in range(4) for j in range(4) for k in range(4)]
    cloud = tmp_path / "cloud.csv"
    cloud.write_text("\n".join(rows) + "\n")
    data["insert"][0]["file"] = str(cloud)
    path = tmp_path / f"cloud_lb{load_balance_every}_vm{int(virtual_mass)}.toml"
    path.write_text(grainflow.check_case(data, source=str(SETTLING)).to_toml())
    return path


@pytest.mark.parametrize("virtual_mass", [False, True])
def test_coupled_load_balancing_on_two_ranks_matches_one_rank(tmp_path, virtual_mass):
    """A coupled run re-balanced on 2 ranks equals the plain run on 1 rank (same tolerance and reason as
    test_two_ranks_stacked_in_z_match_one_rank: a fluid field lost or misplaced when the blocks move — a stale
    ∂α_f/∂t history, a zeroed ghost layer, a velocity moved to the wrong cell — changes the drag on the spheres
    far above round-off)."""
    import json

    from grainflow.simulation import Simulation

    plain, balanced = _cloud_case(tmp_path, 0, virtual_mass), _cloud_case(tmp_path, 500, virtual_mass)
    probe = Simulation(balanced, out=tmp_path / "probe")
    probe.engine.setup()
    cuts0 = probe.engine.decomposition_cuts()[2]
    probe.advance(until=0.005)
    assert probe.engine.rebalance_count > 0 and probe.engine.decomposition_cuts()[2] != cuts0
    one = run_cli(["run", str(plain), "--out", str(tmp_path / "np1"), "--no-progress"])
    assert one.returncode == 0, one.stderr
    two = run_cli(["run", str(balanced), "--out", str(tmp_path / "np2"), "--no-progress"], ranks=2)
    assert two.returncode == 0, two.stderr
    info = json.loads((tmp_path / "np2" / "run.json").read_text())
    assert info["rebalances"] >= 3  # the cuts moved at the start and again (twice) as the cloud fell
    a, b = read_timeseries(tmp_path / "np1" / "timeseries.csv"), read_timeseries(tmp_path / "np2" / "timeseries.csv")
    assert np.array_equal(a["time"], b["time"]) and a["time"][-1] == pytest.approx(0.12)
    assert np.all(b["ke_translational"][1:] > 0)
    rel = np.abs(a["ke_translational"] - b["ke_translational"]) / np.maximum(a["ke_translational"], 1e-30)
    assert np.max(rel[1:]) < 1e-9


def test_coupled_load_balanced_restart_is_bit_for_bit(tmp_path):
    """A re-balanced coupled run on 2 ranks restarted from a checkpoint taken after the cuts moved continues
    bit for bit: the checkpoint holds the cuts, and the fluid is rebuilt on them before its state is read."""
    import json

    case = _cloud_case(tmp_path, 500)
    text = case.read_text().replace("checkpoint_every = 0.0", "checkpoint_every = 0.04")
    assert "checkpoint_every = 0.04" in text
    case.write_text(text)
    straight = run_cli(["run", str(case), "--out", str(tmp_path / "straight"), "--no-progress"], ranks=2)
    assert straight.returncode == 0, straight.stderr
    first = run_cli(["run", str(case), "--out", str(tmp_path / "re"), "--end-time", "0.08", "--no-progress"],
                    ranks=2)
    assert first.returncode == 0, first.stderr
    assert json.loads((tmp_path / "re" / "run.json").read_text())["rebalances"] >= 2
    cont = run_cli(["run", str(case), "--out", str(tmp_path / "re"), "--restart", "--no-progress"], ranks=2)
    assert cont.returncode == 0, cont.stderr
    for name in ("timeseries.csv", "checkpoints/checkpoint_000000012000.rank00000.gfc"):
        assert (tmp_path / "re" / name).exists(), name
    assert (tmp_path / "re" / "timeseries.csv").read_bytes() == (tmp_path / "straight" / "timeseries.csv").read_bytes()
    a, b = _final_particles(tmp_path / "straight"), _final_particles(tmp_path / "re")
    assert np.array_equal(a["x"], b["x"]) and np.array_equal(a["v"], b["v"])


def _final_particles(out: Path) -> dict[str, np.ndarray]:
    import xml.etree.ElementTree as ET

    meshio = pytest.importorskip("meshio")
    last = ET.parse(out / "particles.pvd").getroot().findall(".//DataSet")[-1].get("file")
    ids, x, v = [], [], []
    for piece in ET.parse(out / last).getroot().iter("Piece"):
        m = meshio.read(str((out / last).parent / piece.get("Source")))
        ids.append(m.point_data["id"])
        x.append(m.points)
        v.append(m.point_data["v"])
    order = np.argsort(np.concatenate(ids))
    return {"x": np.concatenate(x)[order], "v": np.concatenate(v)[order]}
