"""``grainflow validate settling``: the settling.csv table and the v(z) plot of the quick matrix.

The fast test runs the cheapest cell of the quick matrix (3 mm, V_cell/V_p = 30, corner: ~4 s) through the same
code path and checks its physics against the isolated-sphere Schiller–Naumann terminal velocity (H1, 0.3657 m/s)
within 2 % (coupled single sphere at V_cell/V_p >= 15: the gate; measured +0.1 %). The whole quick matrix
(8 runs, ~1.5 min) is slow tier.
"""

from __future__ import annotations

import csv

import pytest

from grainflow.validate.settling import COLUMNS, SettlingRun, quick_matrix, run_matrix, run_one


def _rows(path):
    with open(path, newline="") as f:
        return list(csv.DictReader(f))


def test_one_run_table_and_plot(tmp_path):
    res = run_matrix([SettlingRun(3e-3, 30.0, "corner")], tmp_path, log=lambda s: None)
    rows = _rows(res["csv"])
    assert len(rows) == 1 and tuple(rows[0]) == COLUMNS
    r = rows[0]
    assert float(r["v_ref"]) == pytest.approx(0.3657, abs=5e-5)  # docs/settling.md §6 H1, SN
    assert r["terminal"] == "True"
    assert abs(float(r["rel_err"])) < 0.02
    assert float(r["alpha_p"]) > 0.98  # V_cell/V_p = 30: α_f at the particle about 1 − 1/30 spread over 4 cells
    assert res["plot"].stat().st_size > 10_000
    assert res["plot_vs_d"].stat().st_size > 10_000


def test_reference_formulas_against_spec_table():
    """docs/settling.md §6 (independently derived table, 4 digits) and §11 test 7."""
    from grainflow.validate import references as R

    table = {0.5e-3: (0.2044, 0.0720, 0.1081, 0.0681, 0.0695, 0.0690),
             1e-3: (0.8175, 0.1455, 0.1941, 0.1117, 0.1143, 0.1456),
             3e-3: (7.358, 0.3520, 0.3748, 0.2068, 0.2118, 0.3597),
             6e-3: (29.43, 0.5550, 0.5390, 0.2955, 0.3026, 0.5482)}
    fs = (R.stokes, R.gibbs, R.zanke_printed, R.zanke_natural, R.soulsby, R.dietrich_sphere)
    for d, vals in table.items():
        for f, v in zip(fs, vals):
            assert f(d) == pytest.approx(v, rel=6e-4, abs=5e-5), (f.__name__, d)
    assert R.zanke_printed(2.79e-3) * 2.79e-3 / 1e-6 == pytest.approx(1005, abs=1)  # docs/settling.md §7 test 7


def test_gated_configuration_small_sphere(tmp_path):
    """The gate, fast version: 0.5 mm at V_cell/V_p = 30, diffusion void fraction (b = 2 d), Model A, buoyancy
    on, two-way, centre and corner (~4 s each). With the self-disturbance correction (Oseen form): within 2 % of
    the isolated Schiller–Naumann v_s and a position spread <= 1 % (gate at V_cell/V_p >= 15); without it the
    mean |error| is at least 3x larger (the benchmark's requirement; measured 2026-12-15 in this 12 d quick box:
    +2.25/+0.92 % off, -0.00/-0.09 % on; the earlier correction without the volume flow and the interpolation
    factor gave +0.47/-0.42 %). One-way (fluid at rest, correction on): within 0.5 % (only the own volume in α_f
    is removed; measured -0.00 %)."""
    err = {}
    for corr in (False, True):
        for pos in ("centre", "corner"):
            run = SettlingRun(0.5e-3, 30.0, pos, "schiller_naumann", "A", "diffusion", corr)
            row, _ = run_one(run, tmp_path / run.name)
            assert row["terminal"], row
            err[corr, pos] = row["rel_err"]
    on = [err[True, p] for p in ("centre", "corner")]
    off = [err[False, p] for p in ("centre", "corner")]
    assert max(abs(e) for e in on) < 0.02, err
    assert abs(on[0] - on[1]) <= 0.01, err
    assert sum(map(abs, off)) >= 3.0 * sum(map(abs, on)), err
    run = SettlingRun(0.5e-3, 30.0, "centre", "schiller_naumann", "A", "diffusion", True, two_way=False)
    row, _ = run_one(run, tmp_path / run.name)
    assert abs(row["rel_err"]) < 0.005, row


def test_smoothing_with_correction(tmp_path):
    """Exchange smoothing (l = 3 d) together with the self-disturbance correction: the correction takes the
    smoothed kernel width √(b² + 4 l²), so the two no longer over-correct (earlier, with the unsmoothed width:
    -1.5 ... -1.9 % at 0.5 mm). 0.5 mm, V_cell/V_p = 30, centre, Model A (~10 s): within 0.5 %, the gate's
    one-way tolerance, a quarter of the over-correction it replaces (measured 2026-12-15: -0.17 %)."""
    run = SettlingRun(0.5e-3, 30.0, "centre", "schiller_naumann", "A", "diffusion", True, smoothing=3.0)
    row, _ = run_one(run, tmp_path / run.name)
    assert row["terminal"], row
    assert abs(row["rel_err"]) < 0.005, row


def test_cli_refuses_full_matrix(tmp_path, capsys):
    from grainflow.cli import main

    assert main(["validate", "settling", "--out", str(tmp_path)]) == 2
    assert "--quick" in capsys.readouterr().err


@pytest.mark.slow
def test_quick_matrix(tmp_path):
    from grainflow.cli import main

    assert main(["validate", "settling", "--out", str(tmp_path), "--quick"]) == 0
    rows = _rows(tmp_path / "settling.csv")
    assert len(rows) == len(quick_matrix()) == 8
    for r in rows:
        assert r["terminal"] == "True", r
        # Targets: within 5 % at V_cell/V_p = 3 and 2 % at >= 15 for the gated configuration. This
        # default matrix (trilinear, no correction) is reported, not gated; bound it by 25 % so that a broken
        # coupling (or missing buoyancy: +33 % at 3 mm) fails.
        assert abs(float(r["rel_err"])) < 0.25, r


@pytest.mark.slow
def test_gate_matrix(tmp_path):
    """The gate, targeted set (validate.settling.gate_matrix: d 0.5/1/3/6 mm x V_cell/V_p 3/15/30 x
    centre/corner x Models A/B x correction off/on, two-way; one-way at the centre) in the benchmark's 30 x 30 x 70 d
    domain (hours on one core; 6 mm is Froude-similar to 3 mm).

    Asserted, the acceptance criteria (measured 2026-12-15, docs/models/forces/self_disturbance.md): one-way with the
    correction within 0.5 % (measured 0.00 %); two-way with the correction within 2 % and a position spread <= 1 %
    at V_cell/V_p >= 15, within 5 % and spread <= 2 % at 3 (measured: every run within 0.15 %, spreads <= 0.09 %);
    the correction cuts the error at least 3x wherever the uncorrected error exceeds 0.2 % (measured 4.3-966x).
    Below 0.2 % the uncorrected error is within the box's own effects (return flow 0.03 %) and the model's
    residual (+0.04 ... +0.14 %), so the cut is reported, not asserted (3 mm Model B at V_cell/V_p 15/30: 0.4-6x).
    """
    from grainflow.validate.settling import gate_matrix

    res = run_matrix(gate_matrix(), tmp_path, log=lambda s: None)
    for r in res["rows"]:
        assert r["terminal"], r
        if not r["correction"]:
            continue
        e = abs(r["rel_err"])
        if not r["two_way"]:
            assert e < 0.005, r
        else:
            assert e < (0.02 if r["vcell_over_vp"] >= 15 else 0.05), r
    by, err = {}, {}
    for r in res["rows"]:
        if r["two_way"]:
            err[(r["d_mm"], r["vcell_over_vp"], r["model"], r["position"], r["correction"])] = r["rel_err"]
        if r["correction"] and r["two_way"]:
            by.setdefault((r["d_mm"], r["vcell_over_vp"], r["model"]), []).append(r["rel_err"])
    for (d, ratio, m), errs in by.items():
        assert max(errs) - min(errs) <= (0.01 if ratio >= 15 else 0.02), (d, ratio, m, errs)
    for (d, ratio, m, pos, corr), off in err.items():
        if not corr and abs(off) > 0.002:
            on = err[(d, ratio, m, pos, True)]
            assert abs(off) >= 3.0 * abs(on), (d, ratio, m, pos, off, on)
