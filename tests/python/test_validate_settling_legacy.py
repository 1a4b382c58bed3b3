"""``grainflow validate settling --legacy``: the dissertation's Tables 5.4/5.5 in the legacy configuration
(no buoyancy, divided void fraction, trilinear interpolation, CFDEMcoupling drag forms; docs/settling.md §3, §4, docs/settling-legacy.md §6).

Fast: the matrix construction, the CLI listing, the table and the trend criteria (checked against the dissertation's
own printed numbers, which satisfy the docs/settling-legacy.md §6 interpretation by construction of that interpretation, and against a
perturbed copy, which must fail), and one cheap legacy run (3 mm, V_cell/V_p = 30, origin: ~5 s) whose terminal
drag must equal the full weight (the no-buoyancy state). Slow: the whole default legacy matrix and its trends.
"""

from __future__ import annotations

import copy
import math

import pytest

from grainflow.analysis.settling_ode import terminal_velocity
from grainflow.validate.settling import RHO_P, G, SettlingRun, run_matrix
from grainflow.validate.settling_legacy import (LEGACY_DRAGS, TABLE_5_4, TABLE_5_5, legacy_matrix, legacy_table,
                                                legacy_trends)


def test_legacy_matrix_construction():
    runs = legacy_matrix()
    assert len(runs) == 24 + 9 - 2 == len({r.name for r in runs})  # KH, ratio 3, origin, no smoothing in both
    for r in runs:
        assert (r.buoyancy, r.void_fraction, r.model, r.correction, r.two_way) == (False, "divided", "B", False, True)
        assert r.drag in LEGACY_DRAGS
    for (ratio, pos, sm), vals in TABLE_5_4.items():
        for d in vals:
            hits = [r for r in runs if (r.drag, r.d, r.ratio, r.position, r.smoothing)
                    == ("koch_hill_cfdem", d * 1e-3, ratio, pos, sm)]
            assert len(hits) == 1, (ratio, pos, sm, d)
    t55 = {(round(r.d * 1e3, 6), r.drag) for r in runs if (r.ratio, r.position, r.smoothing) == (3.0, "corner", 0.0)}
    assert t55 == {(d, drag) for d in (0.5, 1.0, 3.0) for drag in LEGACY_DRAGS}
    full = legacy_matrix(models=("A", "B"), table55_d_mm="all")
    assert len(full) == 2 * (24 + 24 - 2)
    assert {r.width_d for r in full if r.d < 0.3e-3} == {60.0}  # 0.1 mm: the dissertation's 60 d cylinder width
    with pytest.raises(ValueError, match="allowed"):
        legacy_matrix(table55_d_mm=(0.7,))


def test_cli_lists_legacy_and_full_matrix(capsys, tmp_path):
    from grainflow.cli import main

    assert main(["validate", "settling", "--out", str(tmp_path), "--legacy", "--list"]) == 0
    assert capsys.readouterr().out.strip().endswith("31 settling runs")
    assert main(["validate", "settling", "--out", str(tmp_path), "--full", "--list"]) == 0
    assert capsys.readouterr().out.strip().endswith(f"{8 * 3 * 5 * 2 * 2 * 2 * 8} settling runs")
    assert main(["validate", "settling", "--out", str(tmp_path), "--full", "--list", "--diameters", "0.5,3",
                 "--drags", "di_felice", "--models", "B"]) == 0
    assert capsys.readouterr().out.strip().endswith(f"{2 * 3 * 5 * 2 * 2} settling runs")
    assert main(["validate", "settling", "--out", str(tmp_path), "--full", "--list", "--drags", "ergun"]) == 2
    assert "allowed" in capsys.readouterr().err
    assert not list(tmp_path.iterdir())  # --list runs nothing


def _printed_rows(model="B"):
    """The dissertation's Tables 5.4 and 5.5 as settling.csv rows (v_ref: the H2 law). Koch–Hill at ratio 3,
    origin, no smoothing is printed twice (Table 5.4: 0.1626/0.3041, Table 5.5: 0.162/0.298 m/s); Table 5.4's
    value is used. F_z of the Table 5.4 rows: Table 5.5's F_D,z of the same d (5.4 prints none)."""
    rows = []

    def row(d, drag, ratio, pos, sm, v, f=float("nan")):
        rows.append({"d_mm": d, "drag": drag, "model": model, "voidfraction": "divided", "buoyancy": False,
                     "vcell_over_vp": ratio, "position": pos, "smoothing": sm, "v_sim": v,
                     "v_ref": terminal_velocity(drag, d * 1e-3, buoyancy=False), "alpha_p": 0.9, "u_self": 0.0,
                     "terminal": True, "f_z": f})

    for (d, drag), (f, v, _re) in TABLE_5_5.items():
        if drag != "koch_hill_cfdem" or d not in (1.0, 3.0):  # those two: Table 5.4's 4-digit values below
            row(d, drag, 3.0, "corner", 0.0, v, f)
    for (ratio, pos, sm), vals in TABLE_5_4.items():
        for d, v in vals.items():
            row(d, "koch_hill_cfdem", ratio, pos, sm, v, TABLE_5_5[(d, "koch_hill_cfdem")][0])
    return rows


def test_trends_on_the_printed_tables():
    """The docs/settling-legacy.md §6 trend criteria applied to the dissertation's own numbers: every trend holds except three that the
    spec flags — 6 mm Gidaspow's drag 2 % below the weight (not terminal, docs/settling-legacy.md §6 / erratum 9), the 0.1 mm ordering
    (printed Gidaspow = Koch–Hill = 0.0123 m/s; the laws give Gidaspow < Koch–Hill there) and "Table 5.5 vs law"
    through Table 5.4's value of the shared configuration (3 mm, ratio 3, origin: 0.3041 = +2.4 % of the law,
    outside 2 %; Table 5.5 prints 0.298 = +0.4 % for the same configuration)."""
    rows = _printed_rows()
    verdict = {t["trend"]: t for t in legacy_trends(rows)}
    failing = {k for k, t in verdict.items() if not t["ok"]}
    assert failing == {"drag = weight", "model ordering (0.1 mm)", "Table 5.5 vs law"}, verdict
    assert "-2.1" in verdict["drag = weight"]["detail"]  # 2.7143e-3 / 2.7737e-3 − 1 = −2.14 %
    assert "+2.4" in verdict["Table 5.5 vs law"]["detail"] and "3 mm" in verdict["Table 5.5 vs law"]["detail"]
    for name in ("origin near law", "smoothed near law", "centre higher at ratio 3 (1 mm)", "centre excess decreases with "
                 "ratio (3 mm)", "model ordering (3 mm)", "model ordering (0.5 mm)", "model ordering (1 mm)"):
        assert verdict[name]["ok"], verdict[name]
    # a perturbed copy: centre no smoothing at ratio 3 equal to origin -> that trend must fail
    bad = copy.deepcopy(rows)
    for r in bad:
        if (r["position"], r["smoothing"], r["vcell_over_vp"], r["d_mm"]) == ("centre", 0.0, 3.0, 1.0):
            r["v_sim"] = TABLE_5_4[(3.0, "corner", 0.0)][1.0]
    v2 = {t["trend"]: t["ok"] for t in legacy_trends(bad)}
    assert not v2["centre higher at ratio 3 (1 mm)"] and not v2["centre excess decreases with ratio (1 mm)"]


def test_table_sets_grainflow_beside_printed():
    rows = _printed_rows()
    for r in rows:
        r["v_sim"] *= 1.01  # "grainflow" = printed + 1 %
    text = legacy_table(rows)
    assert "Table 5.4" in text and "Table 5.5" in text
    line = next(s for s in text.splitlines() if s.startswith("| 15 | centre | no | 3 |"))
    assert "| 0.3100 | 0.3131 | +1.00 |" in line, line
    line = next(s for s in text.splitlines() if s.startswith("| 1 | Gidaspow |"))
    assert "| 0.202 | 0.2040 | +1.00 |" in line, line


def test_one_legacy_run_drag_equals_weight(tmp_path):
    """3 mm, V_cell/V_p = 30, origin, Koch–Hill (CFDEM), Model B, no buoyancy, divided. Terminal fluid force =
    ρ_p V_p g within 0.5 % (no buoyancy: the full weight; with buoyancy it would be 40 % less; the 0.5 % is the
    terminal criterion of docs/settling.md §5). v_s within 3 % of the H2 law 0.2969 m/s (docs/settling-legacy.md §6: the dissertation's origin
    entries lie within 2.4 % at 3 mm; here measured −0.2 %, see docs/settling-legacy.md)."""
    res = run_matrix([SettlingRun(3e-3, 30.0, "corner", "koch_hill_cfdem", "B", "divided", buoyancy=False)],
                     tmp_path, log=lambda s: None)
    r = res["rows"][0]
    assert r["buoyancy"] is False and r["terminal"], r
    assert r["v_ref"] == pytest.approx(0.2969, abs=5e-5)  # docs/settling.md §6 H2, KH CFDEM
    w = RHO_P * math.pi / 6.0 * 27e-9 * G
    assert r["f_z"] == pytest.approx(w, rel=0.005), r
    assert abs(r["rel_err"]) < 0.03, r
    assert res["legacy_report"].read_text().count("| 30 | origin (corner) | no | 3 |") == 1


@pytest.fixture(scope="module")
def legacy_rows(tmp_path_factory):
    """The default legacy matrix (31 runs, Model B; ~15 min on one loaded core), run once for the slow tests."""
    return run_matrix(legacy_matrix(), tmp_path_factory.mktemp("legacy"), log=lambda s: None)["rows"]


#: Trends of docs/settling-legacy.md §6 that grainflow reproduces (measured 2026-12-15, docs/settling-legacy.md), and those it does
#: not, because grainflow's drag law sees the α_f that the divided model deposits (0.941 interpolated at the
#: origin, V_cell/V_p = 3) and the dissertation's runs evidently did not (docs/settling-legacy.md §6 "open question").
REPRODUCED = ("smoothed near law", "centre higher at ratio 3 (1 mm)", "centre higher at ratio 3 (3 mm)",
              "centre excess decreases with ratio (1 mm)", "centre excess decreases with ratio (3 mm)",
              "model ordering (1 mm)", "model ordering (3 mm)", "drag = weight")
NOT_REPRODUCED = ("origin near law", "Table 5.5 vs law", "model ordering (0.5 mm)")


@pytest.mark.slow
def test_legacy_matrix_trends(legacy_rows):
    """Criteria and tolerances: grainflow.validate.settling_legacy.legacy_trends. Every run terminal; the trends
    of REPRODUCED hold; and every v_s is explained by the law at the α_f and u_z the drag law saw (within 1 %:
    window means stand in for the fluctuating values; measured ≤ 0.75 %, the centre at ratio 3) — that is the
    answer grainflow gives to docs/settling-legacy.md §6's open question."""
    from grainflow.validate.settling_legacy import _explained

    for r in legacy_rows:
        assert r["terminal"], r
        assert float(r["v_sim"]) == pytest.approx(_explained(r), rel=0.01), r
    verdict = {t["trend"]: t for t in legacy_trends(legacy_rows)}
    for name in REPRODUCED:
        assert verdict[name]["ok"], verdict[name]


@pytest.mark.slow
@pytest.mark.parametrize("name", NOT_REPRODUCED)
@pytest.mark.xfail(strict=True, reason="not reproduced: the drag law sees the divided model's α_f (origin, "
                                       "V_cell/V_p = 3: 0.941), lowering v_s by 2.5-12 % (docs/settling-legacy.md)")
def test_legacy_trends_not_reproduced(legacy_rows, name):
    verdict = {t["trend"]: t for t in legacy_trends(legacy_rows)}
    assert verdict[name]["ok"], verdict[name]
