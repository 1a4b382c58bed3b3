"""The collapse report end to end on engine output: cases/collapse_fast_3mm_small, run and reported.

Default tier: the small case with the gate started early and a 0.1 s end time (about 15 s); it
checks the report files, that the analysis finds the frozen layer exactly where the case file put
it, and that the kinetic energies computed from the particle frames (I = 2/5 m r², docs/collapse.md §6.9) equal
the engine's time series, and that the contacts counted from positions equal the engine's count. Slow tier: the whole small case (about 2 minutes) with loose physical
bounds on the deposit.
"""

from __future__ import annotations

import sys
import tomllib
from pathlib import Path

import numpy as np
import pytest

ROOT = Path(__file__).resolve().parents[2]
sys.path.insert(0, str(ROOT / "python"))

from grainflow.analysis.collapse_setup import gate_pieces  # noqa: E402
from grainflow.case import check_case, read_particle_file  # noqa: E402
from grainflow.report.collapse_report import write_collapse_report  # noqa: E402

SMALL = ROOT / "cases" / "collapse_fast_3mm_small" / "case.toml"


def _short_case(t_gate: float, end: float, markers: bool = False):
    with open(SMALL, "rb") as f:
        data = tomllib.load(f)
    if markers:  # marker layers of 1 cm (tags only: the run is otherwise the same)
        data["prepare"] = [{"kind": "mark", "layer_thickness": 0.01}]
    data["simulation"]["end_time"] = end
    data["simulation"]["progress"] = False
    gate = next(w for w in data["walls"] if w["name"] == "gate")
    gate["motion"]["pieces"] = gate_pieces(t_gate)
    data["output"]["checkpoint_every"] = 0.0
    return check_case(data, source=str(SMALL))


def _check_common(out: Path, rep: dict):
    for p in rep["plots"] + [rep["markdown"]]:
        assert p.exists() and p.stat().st_size > 0, p
    md = rep["markdown"].read_text()
    assert "| quantity | grainflow | tests | dissertation DEM |" in md
    an = rep["analysis"]
    # The frozen layer does not move and is found by its material: z_L equals the file's mean top.
    layer = read_particle_file(SMALL.parent / "fixed_layer.csv", "csv")
    assert an.z_L == pytest.approx(float(np.mean(layer["position"][:, 2] + layer["radius"])), rel=1e-12)
    # Energies from the frames against the engine's time series at the same times: the same sums
    # of doubles in another order, so they agree to rounding (1e-9 leaves room for 1e5 terms).
    ts = an.timeseries
    for t, (e_t, e_r) in zip(an.frames_t, an.energy_frames):
        k = int(np.argmin(np.abs(ts["time"] - t)))
        assert abs(ts["time"][k] - t) < 1e-9
        assert e_t == pytest.approx(ts["ke_translational"][k], rel=1e-9, abs=1e-300)
        assert e_r == pytest.approx(ts["ke_rotational"][k], rel=1e-9, abs=1e-300)
    # Contacts counted from positions (pairs with overlap, plus mobile particles overlapping a plane or
    # the moved gate rectangle) equal the engine's own count exactly: an independent check of both the
    # wall-motion integration and the contact census.
    for t, c in zip(an.frames_t, an.contacts):
        k = int(np.argmin(np.abs(ts["time"] - t)))
        assert c["mobile_mobile"] + c["mobile_fixed"] + c["fixed_fixed"] + c["wall"] == ts["contacts"][k]
    return an


def _check_marker_png(path):
    """The marker plot shows both layer colours (odd tags C0, even tags C3) and the grey untagged layer, in
    comparable amounts: 1 cm layers of a 1.7 cm-wide column alternate, so neither colour may be missing or
    dominate (a plot of one layer only, or of nothing, fails). Pixels within 0.08 of the colour in RGB."""
    import matplotlib.image as mpimg

    img = mpimg.imread(path)[..., :3]
    counts = {}
    for name, rgb in (("C0", (0x1F, 0x77, 0xB4)), ("C3", (0xD6, 0x27, 0x28)), ("grey", (191, 191, 191))):
        counts[name] = int((np.abs(img - np.array(rgb) / 255.0).max(axis=-1) < 0.08).sum())
    assert min(counts.values()) > 200, counts
    assert 0.25 < counts["C0"] / counts["C3"] < 4.0, counts


def test_collapse_report_on_a_short_run(tmp_path):
    from grainflow.simulation import run

    case = _short_case(t_gate=0.02, end=0.1, markers=True)
    res = run(case, out=tmp_path / "run", progress=False)
    rep = write_collapse_report(res.out, measured="auto")
    an = _check_common(res.out, rep)
    assert rep["plots"][-1].name == "markers.png" and "![markers](markers.png)" in rep["markdown"].read_text()
    _check_marker_png(rep["plots"][-1])
    assert an.geometry.kind == "fast" and an.geometry.gate_start == pytest.approx(0.02)
    assert len(an.frames_t) == 9  # frames at 0.02 ... 0.10 s
    assert "stopped" not in rep["markdown"].read_text()  # the run reached its (shortened) end time


@pytest.mark.slow
def test_collapse_report_on_the_whole_small_case(tmp_path):
    from grainflow.simulation import run

    res = run(SMALL, out=tmp_path / "run", progress=False)
    rep = write_collapse_report(res.out)
    an = _check_common(res.out, rep)
    fin = an.final
    # Loose physical bounds (not a validation: the slice is 3 d thin and the geometry half scale):
    # a dry glass-bead deposit lies between 10 and 35 deg, the front has left the gate by several
    # diameters, the deposit is at rest and holds about as many contacts as the column did.
    assert 10.0 < fin["angle"] < 35.0
    assert fin["runout"] > an.geometry.x0 + 5 * an.d_p
    assert 0.0 < fin["height_above_layer"] < an.h0_measured
    assert an.energy_frames[-1, 0] < 1e-2 * fin["ke_peak"]
    assert fin["contact_ratio"] > 0.8


def test_collapse_report_slow_path_on_a_short_run(tmp_path):
    # The slow-case branch (top/foot angles, E_kin duration, events) on the small case with the gate
    # lifted at 0.7 mm/s for 0.08 s: only that the report is complete and labelled, not physics.
    from grainflow.simulation import run

    with open(SMALL, "rb") as f:
        data = tomllib.load(f)
    data["simulation"].update(end_time=0.1, progress=False)
    gate = next(w for w in data["walls"] if w["name"] == "gate")
    gate["motion"]["pieces"] = [{"t0": 0.02, "t1": float("inf"), "coefficients": [0.0007]}]
    data["output"]["checkpoint_every"] = 0.0
    res = run(check_case(data, source=str(SMALL)), out=tmp_path / "run", progress=False)
    rep = write_collapse_report(res.out, measured="auto")
    an = _check_common(res.out, rep)
    assert an.geometry.kind == "slow"
    assert not any(p.name == "markers.png" for p in rep["plots"])  # no tags, no marker plot
    md = rep["markdown"].read_text()
    assert "`3mm_slow`" in md and "| top slope angle |" in md and "| foot slope angle |" in md
    assert "Scaling laws" not in md  # the planar scaling laws are for the fast collapse
