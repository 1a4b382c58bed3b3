"""Legacy reproduction of the dissertation's settling runs (docs/settling-legacy.md §1, docs/settling.md §3, §4, docs/settling-legacy.md §6).

The legacy configuration is what the dissertation ran (docs/settling.md §3): **no buoyancy** (the named case
option ``coupling.buoyancy = false`` with ``legacy_no_buoyancy = true``; the force set is drag only), the
``divided`` void fraction (29 markers), trilinear interpolation of u and α_f to the particle, the CFDEMcoupling drag
forms (``koch_hill_cfdem``, ``di_felice``, ``gidaspow_cfdem``), Δt_DEM = 1e-5 s, 50 DEM steps per coupling interval,
smoothing off or l_smooth = 3 d_p. The model type is not stated in the dissertation; the CFDEMcoupling settling
tutorial uses Model B (docs/theory/vans.md §3.2), which is the default here, Model A on request.

Departures from the dissertation's set-up (docs/settling.md §2, §2), the same as the physical matrix of
:mod:`grainflow.validate.settling`: a square box 12 d wide (not a 60 d cylinder: the unresolved sphere's return
flow V_p v_s/A is < 1e-4 v_s) and 65 d tall with a 55 d fall (not 0.45 m of a 0.5 m column), uniform cells
everywhere; v_s is the mean over the last 40 % of the fall. 0.1 mm (all-diameter tier only) gets a 60 d wide box,
the dissertation's cylinder diameter, because its Stokes-regime far field is resolved.

Matrices:

* Table 5.4 (sensitivity study, §6.1): Koch–Hill (CFDEM), d ∈ {1, 3} mm × V_cell/V_p ∈ {3, 15, 30} ×
  IP ∈ {origin (= ``corner``), centre} × smoothing ∈ {off, 3 d_p}: 24 runs per model type;
* Table 5.5 (final runs, §6.2): IP origin, V_cell/V_p = 3, no smoothing, drag ∈ {Di Felice, Gidaspow (CFDEM),
  Koch–Hill (CFDEM)} × d ∈ {0.5, 1, 3} mm (default) or all eight diameters (slow tier).

:func:`legacy_table` sets every grainflow value beside the printed one; :func:`legacy_trends` checks the docs/settling-legacy.md §6
interpretation (see its docstring for the criteria and tolerances).
"""

from __future__ import annotations

import math
from pathlib import Path

from grainflow.analysis.settling_ode import terminal_velocity
from grainflow.validate.settling import RHO_P, G, SettlingRun

__all__ = ["TABLE_5_4", "TABLE_5_5", "LEGACY_DRAGS", "legacy_matrix", "legacy_table", "legacy_trends",
           "write_legacy_report"]

#: Dissertation Table 5.4 as printed (docs/settling-legacy.md §6): (ratio, position, smoothing) -> {d_mm: v_s [m/s]}.
#: Position "corner" is the dissertation's "origin"; smoothing is l_smooth / d_p (3 when on).
TABLE_5_4 = {
    (3.0, "corner", 0.0): {1.0: 0.1626, 3.0: 0.3041},
    (3.0, "centre", 0.0): {1.0: 0.1808, 3.0: 0.3493},
    (3.0, "corner", 3.0): {1.0: 0.1623, 3.0: 0.2977},
    (3.0, "centre", 3.0): {1.0: 0.1623, 3.0: 0.2984},
    (15.0, "corner", 0.0): {1.0: 0.1627, 3.0: 0.2994},
    (15.0, "centre", 0.0): {1.0: 0.1668, 3.0: 0.3100},
    (15.0, "corner", 3.0): {1.0: 0.1626, 3.0: 0.2975},
    (15.0, "centre", 3.0): {1.0: 0.1627, 3.0: 0.2984},
    (30.0, "corner", 0.0): {1.0: 0.1627, 3.0: 0.2985},
    (30.0, "centre", 0.0): {1.0: 0.1652, 3.0: 0.3050},
    (30.0, "corner", 3.0): {1.0: 0.1626, 3.0: 0.2974},
    (30.0, "centre", 3.0): {1.0: 0.1628, 3.0: 0.2983},
}

#: Dissertation Table 5.5 as printed (docs/settling-legacy.md §6): (d_mm, drag) -> (F_D,z [N], v_s [m/s], Re_p [-]).
TABLE_5_5 = {
    (0.1, "di_felice"): (1.2840e-08, 0.0118, 1.18),
    (0.1, "gidaspow_cfdem"): (1.2841e-08, 0.0123, 1.29),
    (0.1, "koch_hill_cfdem"): (1.2841e-08, 0.0123, 1.29),
    (0.5, "di_felice"): (1.6055e-06, 0.097, 49),
    (0.5, "gidaspow_cfdem"): (1.6050e-06, 0.104, 52),
    (0.5, "koch_hill_cfdem"): (1.6052e-06, 0.101, 51),
    (1.0, "di_felice"): (1.2844e-05, 0.184, 184),
    (1.0, "gidaspow_cfdem"): (1.2841e-05, 0.202, 202),
    (1.0, "koch_hill_cfdem"): (1.2841e-05, 0.162, 162),
    (2.0, "di_felice"): (1.0276e-04, 0.310, 621),
    (2.0, "gidaspow_cfdem"): (1.0273e-04, 0.365, 729),
    (2.0, "koch_hill_cfdem"): (1.0273e-04, 0.240, 481),
    (3.0, "di_felice"): (3.4673e-04, 0.407, 1222),
    (3.0, "gidaspow_cfdem"): (3.4672e-04, 0.508, 1523),
    (3.0, "koch_hill_cfdem"): (3.4671e-04, 0.298, 893),
    (4.0, "di_felice"): (8.2131e-04, 0.489, 1954),
    (4.0, "gidaspow_cfdem"): (8.2184e-04, 0.640, 2559),
    (4.0, "koch_hill_cfdem"): (8.2186e-04, 0.345, 1381),
    (5.0, "di_felice"): (1.6051e-03, 0.560, 2798),
    (5.0, "gidaspow_cfdem"): (1.6054e-03, 0.764, 3821),
    (5.0, "koch_hill_cfdem"): (1.6052e-03, 0.387, 1935),
    (6.0, "di_felice"): (2.7722e-03, 0.624, 3742),
    (6.0, "gidaspow_cfdem"): (2.7143e-03, 0.883, 5296),
    (6.0, "koch_hill_cfdem"): (2.7737e-03, 0.425, 2548),
}

#: The CFDEMcoupling drag forms of Table 5.5, and their printed names.
LEGACY_DRAGS = {"di_felice": "Di Felice", "gidaspow_cfdem": "Gidaspow", "koch_hill_cfdem": "Koch & Hill"}
_TABLE_5_5_D_MM = (0.5, 1.0, 3.0)
_ALL_D_MM = (0.1, 0.5, 1.0, 2.0, 3.0, 4.0, 5.0, 6.0)


def _legacy(d_mm: float, ratio: float, position: str, drag: str, model: str, smoothing: float) -> SettlingRun:
    return SettlingRun(d_mm * 1e-3, ratio, position, drag, model, "divided", False, True, False, smoothing,
                       60.0 if d_mm < 0.3 else 12.0)


def legacy_matrix(models=("B",), table55_d_mm=_TABLE_5_5_D_MM, table54=True) -> list[SettlingRun]:
    """Table 5.4 (24 runs per model, if ``table54``) and Table 5.5 at ``table55_d_mm`` (3 drags each; "all" =
    the eight diameters), legacy configuration, without duplicates (Koch–Hill at ratio 3, origin, no smoothing
    is in both tables)."""
    if table55_d_mm == "all":
        table55_d_mm = _ALL_D_MM
    for d in table55_d_mm:
        if not any(math.isclose(d, x) for x in _ALL_D_MM):
            raise ValueError(f"legacy Table 5.5 diameter {d!r} mm: allowed {', '.join(f'{x:g}' for x in _ALL_D_MM)}")
    runs: list[SettlingRun] = []
    for m in models:
        if table54:
            for d in (1.0, 3.0):
                for (ratio, pos, sm) in TABLE_5_4:
                    runs.append(_legacy(d, ratio, pos, "koch_hill_cfdem", m, sm))
        for d in table55_d_mm:
            for drag in LEGACY_DRAGS:
                run = _legacy(d, 3.0, "corner", drag, m, 0.0)
                if run not in runs:
                    runs.append(run)
    return runs


def _key(r: dict) -> tuple:
    return (str(r["model"]), str(r["drag"]), round(float(r["d_mm"]), 6), float(r["vcell_over_vp"]),
            str(r["position"]), float(r["smoothing"]))


def _legacy_rows(rows: list[dict]) -> dict:
    return {_key(r): r for r in rows if str(r["buoyancy"]) == "False" and str(r["voidfraction"]) == "divided"}


def _pct(a: float, b: float) -> str:
    return "–" if not (math.isfinite(a) and math.isfinite(b)) else f"{100.0 * (a / b - 1.0):+.2f}"


def _explained(r: dict) -> float:
    """v_s that the law gives at the α_f the drag law used, in the fluid velocity u_z seen at the particle:
    K(α_f, |w|)|w| = ρ_p V_p g for the slip |w|, then v_s = |w| − u_z (u_z < 0: the fluid is dragged down)."""
    a, u = float(r["alpha_p"]), float(r["u_self"])
    if not (math.isfinite(a) and math.isfinite(u)):
        return float("nan")
    return terminal_velocity(str(r["drag"]), float(r["d_mm"]) * 1e-3, buoyancy=False, alpha_f=a,
                             model=str(r["model"])) - u


def legacy_table(rows: list[dict]) -> str:
    """Markdown tables (one pair per model type found in ``rows``): each grainflow v_s beside the printed
    Table 5.4 / 5.5 value, the no-buoyancy law (docs/settling.md §6 H2), α_f used by the drag law, u_z at the particle and
    the v_s that these two explain (:func:`_explained`; it equals grainflow's v_s when the run is terminal and the
    drag law saw exactly these window means)."""
    by = _legacy_rows(rows)
    out = []
    for m in sorted({k[0] for k in by}):
        t4 = [f"### Table 5.4 (Koch–Hill CFDEM), Model {m}", "",
              "| V_cell/V_p | position | smoothing | d [mm] | printed v_s | grainflow v_s | vs printed [%] | "
              "law H2 | vs law [%] | printed vs law [%] | α_f used | u_z at p [m/s] | law(α_f) − u_z | terminal |",
              "|---|---|---|---|---|---|---|---|---|---|---|---|---|---|"]
        n4 = 0
        for (ratio, pos, sm), vals in TABLE_5_4.items():
            for d, printed in vals.items():
                r = by.get((m, "koch_hill_cfdem", d, ratio, pos, sm))
                if r is None:
                    continue
                n4 += 1
                v, ref = float(r["v_sim"]), float(r["v_ref"])
                t4.append(f"| {ratio:g} | {'origin (corner)' if pos == 'corner' else pos} | "
                          f"{'3 d' if sm else 'no'} | {d:g} | {printed:.4f} | {v:.4f} | {_pct(v, printed)} | "
                          f"{ref:.4f} | {_pct(v, ref)} | {_pct(printed, ref)} | {float(r['alpha_p']):.4f} | "
                          f"{float(r['u_self']):+.2e} | {_explained(r):.4f} | {r['terminal']} |")
        t5 = [f"### Table 5.5 (origin, V_cell/V_p = 3, no smoothing), Model {m}", "",
              "| d [mm] | drag | printed F_D,z [N] | grainflow F_z [N] | ρ_p V_p g [N] | printed v_s | grainflow v_s | "
              "vs printed [%] | law H2 | vs law [%] | α_f used | u_z at p [m/s] | law(α_f) − u_z | terminal |",
              "|---|---|---|---|---|---|---|---|---|---|---|---|---|---|"]
        n5 = 0
        for (d, drag), (f_p, v_p, _re) in TABLE_5_5.items():
            r = by.get((m, drag, d, 3.0, "corner", 0.0))
            if r is None:
                continue
            n5 += 1
            v, ref = float(r["v_sim"]), float(r["v_ref"])
            w = RHO_P * math.pi / 6.0 * (d * 1e-3) ** 3 * G
            t5.append(f"| {d:g} | {LEGACY_DRAGS[drag]} | {f_p:.4e} | {float(r['f_z']):.4e} | {w:.4e} | {v_p:.4g} | "
                      f"{v:.4f} | {_pct(v, v_p)} | {ref:.4f} | {_pct(v, ref)} | {float(r['alpha_p']):.4f} | "
                      f"{float(r['u_self']):+.2e} | {_explained(r):.4f} | {r['terminal']} |")
        if n4:
            out += t4 + [""]
        if n5:
            out += t5 + [""]
    return "\n".join(out)


def legacy_trends(rows: list[dict]) -> list[dict]:
    """The docs/settling-legacy.md §6 trends of the dissertation, checked on grainflow's legacy rows (per model type). Each entry:
    ``{"trend", "model", "ok", "detail"}``; a trend without the rows it needs is left out.

    1. ``origin near law`` and ``smoothed near law``: every origin (no smoothing) entry, and every smoothed entry,
       of Table 5.4 within 0.5 % (1 mm) and 3 % (3 mm) of the no-buoyancy Koch–Hill law (the dissertation: 0.3 %
       and 2.4 % for both groups together, docs/settling-legacy.md §6; the margin is the rounding of a 4-digit table plus the 0.5 %
       terminal-velocity criterion of docs/settling.md §5).
    2. ``centre higher at ratio 3``: centre, no smoothing, at V_cell/V_p = 3 faster than origin, no smoothing,
       by more than 1 % (the dissertation: +11 % at 1 mm, +15 % at 3 mm against its origin entry).
    3. ``centre excess decreases with ratio``: the position sensitivity |centre/origin − 1| (no smoothing)
       decreases strictly from V_cell/V_p = 3 to 15 to 30 (docs/settling.md §7 test 2: "the sensitivity must decrease with
       the ratio"; the dissertation's excess is positive at every ratio, the detail shows the signs).
    4. ``model ordering``: the order of v_s of the three Table 5.5 drags per d equals the order of their
       no-buoyancy laws (docs/settling-legacy.md §6: "this ordering is that of the laws' dilute limits"): Di Felice < Koch–Hill <
       Gidaspow at 0.5 mm, Koch–Hill < Di Felice < Gidaspow from 1 mm on. At 0.1 mm the laws give Di Felice <
       Gidaspow < Koch–Hill, while docs/settling-legacy.md §6 states Koch–Hill below Gidaspow (the printed values are a tie, 0.0123).
    5. ``Table 5.5 vs law``: every Table 5.5 run within 2 % of its no-buoyancy law at d >= 0.5 mm (the
       dissertation's runs: within 0.5 %, Koch–Hill 0.5 mm −1.5 %, docs/settling-legacy.md §4; plus the 0.5 % rounding of its
       3-digit values).
    6. ``drag = weight``: terminal fluid force F_z within 1 % of ρ_p V_p g (the buoyancy state, docs/settling.md §5).
    """
    by = _legacy_rows(rows)
    res = []
    for m in sorted({k[0] for k in by}):
        kh = {k[2:]: r for k, r in by.items() if k[0] == m and k[1] == "koch_hill_cfdem"}
        for group, pick in (("origin", lambda pos, sm: pos == "corner" and not sm),
                            ("smoothed", lambda pos, sm: bool(sm))):
            worst = {}
            for (d, ratio, pos, sm), r in kh.items():
                if (ratio, pos, sm) in TABLE_5_4 and d in (1.0, 3.0) and pick(pos, sm):
                    e = float(r["v_sim"]) / float(r["v_ref"]) - 1.0
                    if d not in worst or abs(e) > abs(worst[d][0]):
                        worst[d] = (e, ratio, pos, sm)
            if worst:
                ok = all(abs(e) <= (0.005 if d == 1.0 else 0.03) for d, (e, *_x) in worst.items())
                det = "; ".join(f"{d:g} mm worst {100 * e:+.2f} % (ratio {ra:g}, {p}, smoothing {s:g} d)"
                                for d, (e, ra, p, s) in sorted(worst.items()))
                res.append({"trend": f"{group} near law", "model": m, "ok": ok, "detail": det})
        for d in (1.0, 3.0):
            ex = {}
            for ratio in (3.0, 15.0, 30.0):
                c, o = kh.get((d, ratio, "centre", 0.0)), kh.get((d, ratio, "corner", 0.0))
                if c is not None and o is not None:
                    ex[ratio] = float(c["v_sim"]) / float(o["v_sim"]) - 1.0
            if 3.0 in ex:
                res.append({"trend": f"centre higher at ratio 3 ({d:g} mm)", "model": m, "ok": ex[3.0] > 0.01,
                            "detail": f"centre/origin − 1 = {100 * ex[3.0]:+.2f} % (printed "
                                      f"{100 * (TABLE_5_4[(3.0, 'centre', 0.0)][d] / TABLE_5_4[(3.0, 'corner', 0.0)][d] - 1):+.2f} %)"})
            if len(ex) == 3:
                res.append({"trend": f"centre excess decreases with ratio ({d:g} mm)", "model": m,
                            "ok": abs(ex[3.0]) > abs(ex[15.0]) > abs(ex[30.0]),
                            "detail": ", ".join(f"ratio {k:g}: {100 * v:+.2f} %" for k, v in sorted(ex.items()))})
        t55 = {(k[2], k[1]): r for k, r in by.items()
               if k[0] == m and k[1] in LEGACY_DRAGS and k[3:] == (3.0, "corner", 0.0)}
        for d in sorted({k[0] for k in t55}):
            v = {drag: float(t55[(d, drag)]["v_sim"]) for drag in LEGACY_DRAGS if (d, drag) in t55}
            if len(v) < 3:
                continue
            law = {drag: float(t55[(d, drag)]["v_ref"]) for drag in v}
            want, got = sorted(law, key=law.get), sorted(v, key=v.get)
            strict = all(v[x] < v[y] for x, y in zip(got, got[1:]))  # a tie is no ordering
            res.append({"trend": f"model ordering ({d:g} mm)", "model": m, "ok": got == want and strict,
                        "detail": " < ".join(f"{LEGACY_DRAGS[k]} {v[k]:.4f}" for k in got)
                        + ("" if got == want else " (laws: " + " < ".join(LEGACY_DRAGS[k] for k in want) + ")")})
        errs = [(float(r["v_sim"]) / float(r["v_ref"]) - 1.0, d, drag) for (d, drag), r in t55.items() if d >= 0.5]
        if errs:
            e, d, drag = max(errs, key=lambda x: abs(x[0]))
            res.append({"trend": "Table 5.5 vs law", "model": m, "ok": abs(e) <= 0.02,
                        "detail": f"worst {100 * e:+.2f} % ({LEGACY_DRAGS[drag]}, {d:g} mm), {len(errs)} runs"})
        fw = []
        for k, r in by.items():
            if k[0] == m and math.isfinite(float(r["f_z"])):
                w = RHO_P * math.pi / 6.0 * (k[2] * 1e-3) ** 3 * G
                fw.append(float(r["f_z"]) / w - 1.0)
        if fw:
            e = max(fw, key=abs)
            res.append({"trend": "drag = weight", "model": m, "ok": abs(e) <= 0.01,
                        "detail": f"F_z/(ρ_p V_p g) − 1: worst {100 * e:+.3f} % over {len(fw)} runs"})
    return res


def write_legacy_report(rows: list[dict], out: Path) -> Path:
    """``out/settling_legacy.md``: the tables of :func:`legacy_table` and the trend verdicts."""
    lines = ["# Legacy settling (grainflow validate settling --legacy)", "",
             "No buoyancy, divided void fraction, trilinear interpolation, CFDEMcoupling drag forms "
             "(grainflow.validate.settling_legacy). `law H2`: the drag law's isolated-sphere terminal velocity "
             "without buoyancy (docs/settling.md §6).", "", legacy_table(rows), "## Trends (docs/settling-legacy.md §6)", "",
             "| trend | model | verdict | detail |", "|---|---|---|---|"]
    for t in legacy_trends(rows):
        lines.append(f"| {t['trend']} | {t['model']} | {'holds' if t['ok'] else 'DOES NOT HOLD'} | {t['detail']} |")
    path = Path(out) / "settling_legacy.md"
    path.write_text("\n".join(lines) + "\n")
    return path
