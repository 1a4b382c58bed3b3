"""Rank-count invariance of a coupled run: 1, 2 and 3 ranks, uneven splits, several blocks per rank.

Six 3 mm glass spheres settle in water (the set-up of cases/settling_3mm) in a column cut into 5 blocks along z
(34 cells: blocks of 7, 7, 7, 7 and 6 cells), so that 2 ranks own 3 + 2 blocks and 3 ranks 2 + 2 + 1. The spheres
start 1-2 mm above four of the cuts, one of them exactly on a cut and one on a vertex line shared by four cells,
and fall through the cuts within the run: migration, ghost copies and deposition across block and rank edges are
all exercised. They never touch, so the run is not chaotic: differences stay at round-off instead of growing.

What must agree, and how closely (the same reasoning as tests/python/test_mpi_coupled.py):

- the void fraction α_f and the deposited drag coefficient K_pf, bitwise at every output: the deposition sums
  each cell's contributions in a fixed order whatever the split, and the particles they come from move
  bitwise alike over this interval (measured: the fluid velocity differs by at most 3e-18 m/s between the
  splits, below the last bit of the particles' velocities, so no difference reaches them);
- the fluid velocity and pressure, the particles' positions and velocities to 1e-9 relative: the hypre inner
  products and the pressure's null-space projection sum over the ranks in another order, so the fluid differs
  at round-off (|ΔU| ≤ 3e-18 m/s, |Δp| ≤ 5e-14 Pa measured). A real fault — a lost interval of drag, a stale α_f
  at a cut, a particle counted on two ranks — shows orders of magnitude above these bounds.
"""

from __future__ import annotations

import tomllib
import xml.etree.ElementTree as ET
from pathlib import Path

import numpy as np
import pytest

import grainflow
from grainflow.analysis.fluid_io import read_vtr

from conftest import run_cli

ROOT = Path(__file__).resolve().parents[2]
SETTLING = ROOT / "cases" / "settling_3mm" / "case.toml"
BLOCKS = [1, 1, 5]


def _case(tmp_path: Path) -> Path:
    data = tomllib.loads(SETTLING.read_text())
    data["domain"]["blocks"] = BLOCKS
    data["simulation"]["end_time"] = 0.05
    data["output"].update({"every": 0.005, "csv_every": 0.0005, "fluid": True})
    case = grainflow.check_case(data, source=str(SETTLING))
    lo, hi, n = case["domain"]["lo"], case["domain"]["hi"], case["domain"]["cells"]
    h = [(hi[a] - lo[a]) / n[a] for a in range(3)]
    cuts = [lo[2] + k * h[2] for k in (7, 14, 21, 28)]  # Decomposition::uniform: 34 = 7 + 7 + 7 + 7 + 6
    spheres = [
        (0.0, 0.0, cuts[3] + 0.002),                 # vertex line of four cells, 2 mm above a cut
        (0.3 * h[0], -0.8 * h[1], cuts[3] + 0.001),
        (-1.2 * h[0], 1.1 * h[1], cuts[2]),          # exactly on a cut
        (1.5 * h[0], 1.5 * h[1], cuts[2] + 0.0015),
        (-1.6 * h[0], -1.4 * h[1], cuts[1] + 0.002),
        (0.9 * h[0], -1.9 * h[1], cuts[0] + 0.0012),
    ]
    f = tmp_path / "spheres.csv"
    f.write_text("x,y,z,radius\n" + "".join(f"{x!r},{y!r},{z!r},0.0015\n" for x, y, z in spheres))
    d = case.to_dict()
    d["insert"][0]["file"] = str(f)
    path = tmp_path / "case.toml"
    path.write_text(grainflow.check_case(d, source=str(SETTLING)).to_toml())
    return path


def _fluid(out: Path, index: int) -> dict[str, np.ndarray]:
    """Global cell arrays of one fluid output, assembled from its pieces by their extents."""
    master = out / f"fluid_{index:06d}.pvtr"
    root = ET.parse(master).getroot()
    whole = [int(v) for v in root.find("PRectilinearGrid").get("WholeExtent").split()]
    shape = (whole[5] - whole[4], whole[3] - whole[2], whole[1] - whole[0])
    out_arrays: dict[str, np.ndarray] = {}
    filled = np.zeros(shape, dtype=int)
    for piece in root.iter("Piece"):
        e = [int(v) for v in piece.get("Extent").split()]
        sl = (slice(e[4] - whole[4], e[5] - whole[4]), slice(e[2] - whole[2], e[3] - whole[2]),
              slice(e[0] - whole[0], e[1] - whole[0]))
        for name, a in read_vtr(master.parent / piece.get("Source")).items():
            if name not in out_arrays:
                out_arrays[name] = np.full(shape + a.shape[3:], np.nan)
            out_arrays[name][sl] = a
        filled[sl] += 1
    assert np.all(filled == 1), "the pieces do not tile the grid"
    return out_arrays


def _particles(out: Path, index: int) -> dict[str, np.ndarray]:
    meshio = pytest.importorskip("meshio")
    master = out / f"particles_{index:06d}.pvtu"
    ids, x, v = [], [], []
    for piece in ET.parse(master).getroot().iter("Piece"):
        path = master.parent / piece.get("Source")
        if 'NumberOfPoints="0"' in path.read_text(errors="replace")[:2000]:
            continue  # a rank without particles writes an empty piece
        m = meshio.read(str(path))
        ids.append(m.point_data["id"])
        x.append(m.points)
        v.append(m.point_data["v"])
    ids = np.concatenate(ids)
    o = np.argsort(ids)
    return {"id": ids[o], "x": np.concatenate(x)[o], "v": np.concatenate(v)[o]}


@pytest.fixture(scope="module")
def runs(tmp_path_factory) -> dict[int, Path]:
    tmp = tmp_path_factory.mktemp("ranks")
    case = _case(tmp)
    out = {}
    for n in (1, 2, 3):
        r = run_cli(["run", str(case), "--out", str(tmp / f"np{n}"), "--no-progress"], ranks=n)
        assert r.returncode == 0, r.stderr
        out[n] = tmp / f"np{n}"
    return out


def test_outputs_have_one_piece_per_block(runs):
    for n, out in runs.items():
        root = ET.parse(out / "fluid_000001.pvtr").getroot()
        assert len(list(root.iter("Piece"))) == 5, n


N_OUT = 11  # t = 0 .. 0.05 s every 5 ms


@pytest.mark.parametrize("n", [2, 3])
def test_void_fraction_and_deposited_drag_are_bitwise_equal(runs, n):
    assert len(ET.parse(runs[n] / "fluid.pvd").getroot().findall(".//DataSet")) == N_OUT
    for k in range(1, N_OUT):  # output 0 is written before the first interval (α_f = 1, K_pf = 0)
        a, b = _fluid(runs[1], k), _fluid(runs[n], k)
        assert a["alpha_f"].min() < 0.99  # the spheres are in the field (V_p / V_cell = 1/15, spread over cells)
        assert np.array_equal(a["alpha_f"], b["alpha_f"]), k
        assert np.array_equal(a["K_pf"], b["K_pf"]), k
        assert np.max(np.abs(a["U"] - b["U"])) <= 1e-9 * max(np.max(np.abs(a["U"])), 1e-6), k
        assert np.max(np.abs(a["p"] - b["p"])) <= 1e-9 * np.max(np.abs(a["p"])), k


@pytest.mark.parametrize("n", [2, 3])
def test_particles_agree_over_the_run(runs, n):
    pa, pb = _particles(runs[1], N_OUT - 1), _particles(runs[n], N_OUT - 1)
    assert np.array_equal(pa["id"], pb["id"]) and len(pa["id"]) == 6
    dz = pa["x"][:, 2] - _particles(runs[1], 0)["x"][:, 2]
    assert np.all(dz < -0.0035)  # each sphere fell by more than 2 mm + a radius: through its cut
    scale = np.max(np.abs(pa["v"]))
    assert np.max(np.abs(pa["v"] - pb["v"])) <= 1e-9 * scale
    assert np.max(np.abs(pa["x"] - pb["x"])) <= 1e-9 * 0.003


def test_time_series_agree(runs):
    from grainflow.report import read_timeseries

    a = read_timeseries(runs[1] / "timeseries.csv")
    for n in (2, 3):
        b = read_timeseries(runs[n] / "timeseries.csv")
        assert np.array_equal(a["time"], b["time"]) and np.array_equal(a["n_particles"], b["n_particles"])
        ke = np.maximum(a["ke_translational"], 1e-12)
        assert np.max(np.abs(a["ke_translational"] - b["ke_translational"]) / ke) < 1e-9
