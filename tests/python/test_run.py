"""The runner end to end: output files, determinism, bit-for-bit restart,
stale-view protection, an unstable run's last good state, 1 vs 2 ranks, CLI.

Correctness of the physics is tested in the engine's own suites
(tests/cpp/dem) against analytic results and LIGGGHTS; here the assertions
are exact identities (same seed, restart, rank count) and the behaviour a
user relies on.
"""

from __future__ import annotations

import xml.etree.ElementTree as ET
from pathlib import Path

import numpy as np
import pytest

import grainflow
from grainflow.simulation import Simulation, StaleViewError, latest_checkpoint, run

from conftest import CASES, run_cli

PILE = CASES / "small_pile.toml"


def _final_state(result) -> dict[str, np.ndarray]:
    """Particles of the last .pvtu of a run (all pieces), sorted by id, read with meshio."""
    meshio = pytest.importorskip("meshio")
    pvd = ET.parse(result / "particles.pvd").getroot()
    last = pvd.findall(".//DataSet")[-1].get("file")
    master = ET.parse(result / last).getroot()
    ids, x, v = [], [], []
    for piece in master.iter("Piece"):
        m = meshio.read(str((result / last).parent / piece.get("Source")))
        ids.append(m.point_data["id"])
        x.append(m.points)
        v.append(m.point_data["v"])
    ids = np.concatenate(ids)
    order = np.argsort(ids)
    return {"id": ids[order], "x": np.concatenate(x)[order], "v": np.concatenate(v)[order]}


def test_run_writes_series_and_is_deterministic(tmp_path):
    a = run(PILE, out=tmp_path / "a", end_time=0.01)
    b = run(PILE, out=tmp_path / "b", end_time=0.01)
    assert a.steps == 10000
    for f in ("particles.pvd", "timeseries.csv", "case.resolved.toml", "run.json"):
        assert (a.out / f).exists(), f
    ts = a.timeseries()
    assert ts["n_particles"][-1] == 120
    assert ts["contacts"][-1] > 0  # the pile has landed on the floor
    sa, sb = _final_state(a.out), _final_state(b.out)
    assert np.array_equal(sa["x"], sb["x"]) and np.array_equal(sa["v"], sb["v"])


def test_restart_is_bit_for_bit(tmp_path):
    straight = run(PILE, out=tmp_path / "straight", end_time=0.02)
    first = run(PILE, out=tmp_path / "restart", end_time=0.015)
    base = latest_checkpoint(first.out)
    assert base is not None and base.name.endswith("000000015000")
    cont = run(PILE, out=tmp_path / "restart", end_time=0.02, restart=base)
    assert cont.steps == straight.steps
    s, c = _final_state(straight.out), _final_state(cont.out)
    assert np.array_equal(s["id"], c["id"])
    assert np.array_equal(s["x"], c["x"]), "restart diverged from the straight run"
    assert np.array_equal(s["v"], c["v"])
    # The restarted time series continues without duplicated rows: the file is the straight run's, byte for byte.
    t = cont.timeseries()["time"]
    assert np.all(np.diff(t) > 0)
    assert (cont.out / "timeseries.csv").read_bytes() == (straight.out / "timeseries.csv").read_bytes()


def test_timeseries_is_written_in_the_python_csv_form(tmp_path):
    """The engine writes timeseries.csv as Python's csv module with repr() of the floats did (the form of every
    earlier run's file): re-writing the parsed rows that way gives the same bytes."""
    import csv
    import io

    res = run(PILE, out=tmp_path / "a", end_time=0.02)
    raw = (res.out / "timeseries.csv").read_bytes()
    with open(res.out / "timeseries.csv", newline="") as f:
        rows = list(csv.reader(f))
    assert tuple(rows[0]) == tuple(grainflow._engine.Simulation.timeseries_columns())
    assert len(rows) == 1 + 3  # t = 0 and every output.csv_every (= output.every, 10 ms)
    buf = io.StringIO(newline="")
    w = csv.writer(buf)
    w.writerow(rows[0])
    for r in rows[1:]:
        w.writerow([str(int(v)) if c in ("step", "n_particles", "contacts") else repr(float(v))
                    for c, v in zip(rows[0], r)])
    assert buf.getvalue().encode() == raw
    assert rows[-1][1] == "20000" and float(rows[-1][0]) == pytest.approx(0.02)


def test_particle_view_detects_relayout(tmp_path):
    sim = Simulation(PILE, out=tmp_path)
    sim.engine.setup()
    x = sim.particles.x
    assert x.shape == (sim.engine.n_local, 3)
    x0 = np.asarray(x).copy()
    gen = sim.engine.generation
    for _ in range(200):  # until the falling pile triggers a neighbour-list rebuild with a re-sort
        sim.advance(steps=100)
        if sim.engine.generation != gen:
            break
    assert sim.engine.generation != gen, "no re-layout happened in 20000 steps"
    with pytest.raises(StaleViewError):
        np.asarray(x)
    with pytest.raises(StaleViewError):
        x[0]
    assert not np.array_equal(np.asarray(sim.particles.x), x0)  # a fresh view works


def test_unstable_run_stops_and_saves_last_good_state(tmp_path):
    case = grainflow.load_case(PILE).to_dict()
    case["dem"]["dt"] = 2.0e-5       # 11x the Rayleigh bound: contacts blow up
    case["dem"]["allow_large_dt"] = True
    case["insert"][0]["velocity"] = [0.0, 0.0, -3.0]
    c = grainflow.check_case(case, source=str(PILE))
    with pytest.raises(RuntimeError, match="unstable") as err:
        run(c, out=tmp_path, end_time=0.03)
    assert "last_good" in str(err.value)
    assert (tmp_path / "last_good.gfc").exists()
    sim = Simulation(c, out=tmp_path / "reload")
    sim.read_checkpoint(tmp_path / "last_good")
    assert np.all(np.isfinite(np.asarray(sim.particles.x)))


def test_two_ranks_match_one_rank(tmp_path):
    one = run_cli(["run", str(PILE), "--out", str(tmp_path / "np1"), "--end-time", "0.01", "--no-progress"])
    assert one.returncode == 0, one.stderr
    two = run_cli(["run", str(PILE), "--out", str(tmp_path / "np2"), "--end-time", "0.01", "--no-progress"],
                  ranks=2)
    assert two.returncode == 0, two.stderr
    s1, s2 = _final_state(tmp_path / "np1"), _final_state(tmp_path / "np2")
    assert np.array_equal(s1["id"], s2["id"])
    # 10^4 steps of a settling pile: contact forces are summed in another
    # order on two ranks, so agreement is to round-off growth, not bitwise
    # (docs/decisions/0002-determinism.md). 1e-9 m is 3e-7 of a diameter.
    assert np.max(np.abs(s1["x"] - s2["x"])) < 1e-9
    master = ET.parse(next((tmp_path / "np2").glob("particles_000001.pvtu"))).getroot()
    assert len(list(master.iter("Piece"))) == 2


def test_cli_version_check_and_errors(tmp_path):
    r = run_cli(["--version"])
    assert r.returncode == 0 and grainflow.__version__ in r.stdout
    r = run_cli(["check", str(PILE)])
    assert r.returncode == 0 and "Rayleigh time" in r.stdout
    bad = tmp_path / "bad.toml"
    bad.write_text(PILE.read_text().replace("poisson_ratio = 0.3", "poisson_ratio = 0.5"))
    r = run_cli(["check", str(bad)])
    assert r.returncode == 2
    assert "materials[0].poisson_ratio" in r.stderr and "0.5" in r.stderr
    r = run_cli(["run", str(bad)])
    assert r.returncode == 2


def test_callback_sees_each_output_and_can_stop(tmp_path):
    seen = []

    def cb(sim):
        seen.append((sim.step, len(sim.particles), sim.diagnostics()["contacts"]))
        return sim.time < 0.02 - 1e-12

    res = run(PILE, out=tmp_path, callback=cb)
    assert [s for s, _, _ in seen] == [10000, 20000]
    assert res.steps == 20000 and all(n == 120 for _, n, _ in seen)


def _pile_with_z_blocks(tmp_path, load_balance_every: int) -> Path:
    """The pile cut into 4 blocks along z: as it settles, the work moves to the lowest blocks."""
    import tomllib

    data = tomllib.loads(PILE.read_text())
    data["domain"]["cells"] = [6, 2, 12]
    data["domain"]["blocks"] = [1, 1, 4]
    data["domain"]["load_balance_every"] = load_balance_every
    case = grainflow.check_case(data, source=str(PILE))
    path = tmp_path / f"pile_lb{load_balance_every}.toml"
    path.write_text(case.to_toml())
    return path


def test_load_balancing_moves_cuts_and_keeps_the_result(tmp_path):
    plain = _pile_with_z_blocks(tmp_path, 0)
    balanced = _pile_with_z_blocks(tmp_path, 2000)
    sim = Simulation(balanced, out=tmp_path / "probe")
    sim.engine.setup()
    cuts0 = sim.engine.decomposition_cuts()
    sim.advance(until=0.01)
    assert sim.engine.rebalance_count > 0
    assert sim.engine.decomposition_cuts()[2] != cuts0[2]
    assert max(sim.engine.decomposition_cuts()[2]) < max(cuts0[2])  # cuts follow the pile down
    one = run_cli(["run", str(plain), "--out", str(tmp_path / "np1"), "--end-time", "0.01", "--no-progress"])
    two = run_cli(["run", str(balanced), "--out", str(tmp_path / "np2"), "--end-time", "0.01", "--no-progress"],
                  ranks=2)
    assert one.returncode == 0, one.stderr
    assert two.returncode == 0, two.stderr
    s1, s2 = _final_state(tmp_path / "np1"), _final_state(tmp_path / "np2")
    assert np.array_equal(s1["id"], s2["id"])
    # Same tolerance and reason as test_two_ranks_match_one_rank.
    assert np.max(np.abs(s1["x"] - s2["x"])) < 1e-9


def test_mesh_floor_from_stl_equals_plane_floor(tmp_path):
    """A floor given as a two-triangle STL mesh acts exactly as the plane it replaces
    (docs/models/walls/mesh.md): the settled pile is the same to the last bit."""
    import tomllib

    stl = tmp_path / "floor.stl"
    x0, x1, y0, y1 = -0.01, 0.046, -0.01, 0.022  # wider than the box (periodic images in y see it too)
    tri = [((x0, y0, 0), (x1, y0, 0), (x1, y1, 0)), ((x0, y0, 0), (x1, y1, 0), (x0, y1, 0))]
    lines = ["solid floor"]
    for t in tri:
        lines += ["facet normal 0 0 1", "outer loop"] + [f"vertex {p[0]!r} {p[1]!r} {p[2]!r}" for p in t]
        lines += ["endloop", "endfacet"]
    stl.write_text("\n".join(lines + ["endsolid floor", ""]))
    data = tomllib.loads(PILE.read_text())
    data["walls"][0] = {"kind": "mesh", "material": "glass", "file": str(stl)}
    mesh_case = grainflow.check_case(data, source=str(PILE))
    a = run(PILE, out=tmp_path / "plane", end_time=0.01)
    b = run(mesh_case, out=tmp_path / "mesh", end_time=0.01)
    sa, sb = _final_state(a.out), _final_state(b.out)
    assert b.timeseries()["contacts"][-1] > 0
    assert np.array_equal(sa["x"], sb["x"]) and np.array_equal(sa["v"], sb["v"])


def test_unsupported_combinations_are_refused_with_the_key(tmp_path):
    case = grainflow.load_case(PILE).to_dict()
    case["walls"][1]["motion"] = {"kind": "polynomial", "direction": [0.0, 0.0, 1.0],
                                  "pieces": [{"t0": 0.0, "t1": 0.02, "coefficients": [0.1]},
                                             {"t0": 0.01, "t1": 0.03, "coefficients": [0.1]}]}
    with pytest.raises(grainflow.CaseError, match=r"walls\[1\]\.motion\.pieces\[1\]\.t0"):
        Simulation(grainflow.check_case(case, source=str(PILE)), out=tmp_path / "overlap")


def test_callback_error_reaches_the_caller(tmp_path):
    """The engine's loop calls the callback; an exception raised there comes back to run()'s caller as it was."""
    seen = []

    def cb(sim):
        seen.append(sim.step)
        raise ValueError("stop here")

    with pytest.raises(ValueError, match="stop here"):
        run(PILE, out=tmp_path, end_time=0.02, callback=cb)
    assert seen == [10000]


def test_selected_models_in_check_output_and_run_json(tmp_path, capsys):
    """The run log and `grainflow check` name each model the engine selected, read back from the engine's own
    configuration; run.json records them."""
    import json

    from grainflow.cli import main

    assert main(["check", str(PILE)]) == 0
    out = capsys.readouterr().out
    rolling = grainflow.load_case(PILE)["dem"]["rolling_friction"]
    assert f"Selecting dem.rolling_friction: {rolling}" in out
    r = run(PILE, out=tmp_path / "m", end_time=0.0005)
    assert json.loads((r.out / "run.json").read_text())["models"] == {"dem.rolling_friction": rolling}
