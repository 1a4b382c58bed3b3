"""Single-sphere settling validation (the settling benchmark, spec case-settling.md).

Each run is a case file written under ``DIR/runs/<name>/`` and run through :class:`grainflow.Simulation`, so the
benchmark exercises the same path as a user's case. Set-up per run (documented choices):

* box: square, ``n`` cells of edge ``l = (V_cell/V_p · π/6)^{1/3} d`` per side with ``n`` the smallest even number
  giving a width >= ``width_d`` d (the axis x = y = 0 is a grid line), ``height_d`` d high (rounded up to whole
  cells). The gate and the full matrix use the benchmark's 30 × 30 × 70 d domain (``BENCH_WIDTH_D``,
  ``BENCH_HEIGHT_D``; 0.1 mm: 150 d wide); the quick matrix a 12 × 12 × 65 d box. The closed box makes a return
  flow: the smeared sphere's volume flux v_s V_p/(√π b) and its wake's, over the cross-section A (measured at
  3 mm, V_cell/V_p = 3: 0.03 % of v_s at 30 d, so ≈ 0.2 % at 12 d), part of each run's error;
* release at the cell-centre level nearest 5 d below the lid, measuring window the last 40 % of the fall, which
  ends 5 d above the floor (60 d of fall in the 70 d domain, 55 d in the quick box; the reference study's "at least 3 cm"
  bottom margin is dropped);
* positions: ``corner`` x = y = 0 (vertex line of four cells, the dissertation's "origin"), ``centre`` x = y = l/2
  (centre of the cell next to the axis), docs/settling.md §2; ``between25/50/75`` lie 25/50/75 % of the way from the corner
  to the centre on the cell diagonal (the benchmark's "three between");
* water, glass (spec Tables 5.2, 5.3), Δt_DEM = 1e-5 s with ``allow_large_dt`` (no contacts), 50 DEM steps per
  coupling interval, Model A with modified pressure, buoyancy on, walls no-slip, lid open (atmosphere, p = 0);
  interpolation trilinear (the engine default, written into the case);
* options per run: ``buoyancy = False`` (the dissertation's drag-only runs, through the case keys ``buoyancy`` and
  ``legacy_no_buoyancy``; the engine warns), ``smoothing`` (l_smooth / d_p; 0 = off), ``width_d`` (box width / d).

``v_ref`` is the drag law's isolated-sphere terminal velocity (α_f = 1, fluid at rest) from
:mod:`grainflow.analysis.settling_ode`, with buoyancy as the run has it (docs/settling.md §6 H1, or H2 for ``buoyancy = False``).
"""

from __future__ import annotations

import json
import math
import time
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from grainflow.analysis.settling_ode import settle, terminal_velocity
from grainflow.validate.table import write_rows_csv

__all__ = ["SettlingRun", "quick_matrix", "gate_matrix", "full_matrix", "run_one", "run_matrix", "plot_vs_d",
           "COLUMNS", "POSITIONS", "SETTLING_DRAG_LAWS", "ALL_DIAMETERS"]

RHO_P, RHO_F, NU_F, G = 2500.0, 1000.0, 1e-6, 9.81
DT_DEM, N_COUPLE = 1e-5, 50
COLUMNS = ("d_mm", "drag", "model", "voidfraction", "two_way", "buoyancy", "vcell_over_vp", "position", "smoothing",
           "correction", "alpha_p", "u_self", "v_sim", "v_ref", "rel_err", "terminal", "gated", "n_cells",
           "wall_s", "f_z", "width_d")
#: Initial offsets in the cell: fraction of the way from the corner (x = y = 0) to the centre (x = y = l/2).
POSITIONS = {"corner": 0.0, "between25": 0.25, "between50": 0.5, "between75": 0.75, "centre": 1.0}
#: Drag laws of the settling matrix: every registered law with a finite isolated-sphere drag (Ergun is a packed-bed
#: law, zero at α_f = 1, and has no terminal velocity for a single sphere).
SETTLING_DRAG_LAWS = ("schiller_naumann", "di_felice", "gidaspow", "gidaspow_cfdem", "koch_hill_cfdem",
                      "koch_hill_printed", "wen_yu", "beetstra")
#: The issue's diameters [m].
ALL_DIAMETERS = (0.1e-3, 0.5e-3, 1e-3, 2e-3, 3e-3, 4e-3, 5e-3, 6e-3)


@dataclass(frozen=True)
class SettlingRun:
    d: float  # particle diameter [m]
    ratio: float  # V_cell / V_p [-]
    position: str  # "corner" or "centre"
    drag: str = "schiller_naumann"
    model: str = "A"
    void_fraction: str = "trilinear"
    correction: bool = False
    two_way: bool = True  # False: one-way coupling (the fluid at rest feels no particle force)
    buoyancy: bool = True  # False: the dissertation's drag-only runs (legacy reproduction, docs/settling-legacy.md §1)
    smoothing: float = 0.0  # smoothing length l_smooth / d_p [-] (docs/theory/exchange.md §7.6; 0 = off)
    width_d: float = 12.0  # box width / d_p [-]
    height_d: float = 65.0  # box height / d_p [-]: release 5 d below the lid, fall to 5 d above the floor

    @property
    def name(self) -> str:
        return f"d{self.d * 1e3:g}mm_r{self.ratio:g}_{self.position}_{self.drag}_{self.model}_{self.void_fraction}" + (
            "_corr" if self.correction else "") + ("" if self.two_way else "_1way") + (
            "" if self.buoyancy else "_nobuoy") + (f"_smooth{self.smoothing:g}" if self.smoothing else "") + (
            "" if self.width_d == 12.0 else f"_w{self.width_d:g}") + (
            "" if self.height_d == 65.0 else f"_h{self.height_d:g}")


#: The issue's benchmark domain: 30 × 30 × 70 d, release 5 d below the top, a 60 d fall (to 5 d above the floor).
BENCH_WIDTH_D, BENCH_HEIGHT_D = 30.0, 70.0


def gate_matrix(diameters=(0.5e-3, 1e-3, 3e-3, 6e-3), ratios=(3.0, 15.0, 30.0), positions=("centre", "corner"),
                models=("A", "B"), drag="schiller_naumann", width_d=BENCH_WIDTH_D,
                height_d=BENCH_HEIGHT_D) -> list[SettlingRun]:
    """The targeted set of the gate: diffusion void fraction (b = 2 d), correction off/on, one- and
    two-way (one-way at the centre position only: the fluid stays at rest, the position enters through α_f),
    in the benchmark's 30 × 30 × 70 d domain."""
    runs = []
    for d in diameters:
        for r in ratios:
            for m in models:
                for corr in (False, True):
                    for pos in positions:
                        runs.append(SettlingRun(d, r, pos, drag, m, "diffusion", corr, True, width_d=width_d,
                                                height_d=height_d))
                    runs.append(SettlingRun(d, r, "centre", drag, m, "diffusion", corr, False, width_d=width_d,
                                            height_d=height_d))
    return runs


def quick_matrix(**kw) -> list[SettlingRun]:
    """The issue's --quick matrix: {0.5, 3} mm × V_cell/V_p {3, 30} × {centre, corner} × Schiller–Naumann."""
    return [SettlingRun(d, r, p, **kw) for d in (0.5e-3, 3e-3) for r in (3.0, 30.0) for p in ("centre", "corner")]


def full_matrix(diameters=ALL_DIAMETERS, ratios=(3.0, 15.0, 30.0), positions=tuple(POSITIONS),
                smoothing=(0.0, 3.0), corrections=(False, True), models=("A", "B"), drags=SETTLING_DRAG_LAWS,
                void_fraction="diffusion") -> list[SettlingRun]:
    """The issue's full matrix (slow tier): d × V_cell/V_p × 5 positions × smoothing off/on (l = 3 d) × correction
    off/on × Models A/B × each drag law; two-way, buoyancy on, the gated void fraction (diffusion, b = 2 d).
    The benchmark's 30 × 30 × 70 d domain; 0.1 mm gets a 150 d wide box (its far field is resolved).
    Default: 8 × 3 × 5 × 2 × 2 × 2 × 8 = 7680 runs (days on one core); pass subsets."""
    return [SettlingRun(d, r, p, drag, m, void_fraction, corr, True, True, sm,
                        150.0 if d < 0.3e-3 else BENCH_WIDTH_D, BENCH_HEIGHT_D)
            for drag in drags for d in diameters for r in ratios for m in models for corr in corrections
            for sm in smoothing for p in positions]


def _geometry(run: SettlingRun) -> dict:
    d = run.d
    l = (run.ratio * math.pi / 6.0) ** (1.0 / 3.0) * d
    n = 2 * math.ceil(0.5 * run.width_d * d / l)
    nz = math.ceil(run.height_d * d / l)
    h = nz * l
    k = round((h - 5.0 * d) / l - 0.5)  # cell-centre level nearest 5 d below the lid
    z0 = (k + 0.5) * l
    if run.position not in POSITIONS:
        raise ValueError(f"position = {run.position!r}: allowed {', '.join(POSITIONS)}")
    xy = 0.5 * l * POSITIONS[run.position]
    return {"l": l, "n": n, "nz": nz, "h": h, "z0": z0, "xy": xy, "half": 0.5 * n * l}


def _write_case(run: SettlingRun, folder: Path, t_end: float) -> Path:
    g = _geometry(run)
    folder.mkdir(parents=True, exist_ok=True)
    (folder / "sphere.csv").write_text(f"x,y,z,radius\n{g['xy']!r},{g['xy']!r},{g['z0']!r},{run.d / 2!r}\n")
    bw = f"void_fraction_bandwidth = {2.0 * run.d!r}\n" if run.void_fraction == "diffusion" else ""
    if not run.buoyancy:  # the named legacy option (docs/settling-legacy.md §1, requirement 2); forces: drag only
        bw += "buoyancy = false\nlegacy_no_buoyancy = true\n"
    if run.smoothing:
        bw += f"smoothing_length = {run.smoothing * run.d!r}\n"
    text = f"""# grainflow validate settling: {run.name} (written by grainflow.validate.settling)
[simulation]
name = "{run.name}"
end_time = {t_end!r}
coupling_interval = {N_COUPLE}
progress = false

[domain]
lo = [{-g['half']!r}, {-g['half']!r}, 0.0]
hi = [{g['half']!r}, {g['half']!r}, {g['h']!r}]
cells = [{g['n']}, {g['n']}, {g['nz']}]

[dem]
dt = {DT_DEM!r}
allow_large_dt = true

[[materials]]
name = "glass"
density = {RHO_P!r}
youngs_modulus = 2149400000.0
poisson_ratio = 0.3

[[material_pairs]]
a = "glass"
b = "glass"
restitution = 0.98
friction = 0.48
rolling_friction = 0.005

[[insert]]
name = "sphere"
kind = "file"
file = "sphere.csv"
material = "glass"

[cfd]
enabled = true
rho_f = {RHO_F!r}
nu_f = {NU_F!r}
vans_model = "{run.model}"

[cfd.boundary]
z_hi = {{ kind = "atmosphere", pressure = 0.0 }}

[coupling]
drag = "{run.drag}"
void_fraction = "{run.void_fraction}"
interpolation = "trilinear"
{bw}self_disturbance_correction = {str(run.correction).lower()}
two_way = {str(run.two_way).lower()}

[output]
particles = false
fluid = false
"""
    path = folder / "case.toml"
    path.write_text(text)
    return path


def run_one(run: SettlingRun, folder: Path) -> tuple[dict, np.ndarray]:
    """Run one settling case; returns its settling.csv row and the trace (t, z, v_z, F_z, α_f, u_z)."""
    from grainflow.case import load_case
    from grainflow.simulation import Simulation

    g = _geometry(run)
    v_ref = terminal_velocity(run.drag, run.d, rho_p=RHO_P, rho_f=RHO_F, nu_f=NU_F, g=G, buoyancy=run.buoyancy)
    z_end = 5.0 * run.d
    fall = g["z0"] - z_end
    t_end = 1.3 * fall / v_ref + settle(run.drag, run.d, fraction=0.995, buoyancy=run.buoyancy).t_frac
    case = load_case(_write_case(run, folder, t_end))
    sim = Simulation(case, out=folder / "out")
    sim.engine.setup()
    q = sim.step_quantum
    rows = []
    wall0 = time.perf_counter()
    while sim.time < t_end:
        sim.advance(steps=q)
        x, v, f = (np.asarray(getattr(sim.particles, n))[0] for n in ("x", "v", "f_ext"))
        at = sim.engine.fluid_at_particles()
        rows.append((sim.time, x[2], v[2], f[2], at["alpha_f"][0], at["u"][0][2]))
        if x[2] < z_end:
            break
    wall = time.perf_counter() - wall0
    r = np.array(rows)
    z_hi = z_end + 0.4 * fall
    w = (r[:, 1] <= z_hi) & (r[:, 1] >= z_end)
    reached = bool(r[-1, 1] < z_end) and w.sum() >= 4  # else the sphere was far too slow: no value
    nan = float("nan")
    v = -r[w, 2] if reached else np.array([nan, nan])
    first, second = np.array_split(v, 2)
    v_sim = float(v.mean())
    row = {"d_mm": run.d * 1e3, "drag": run.drag, "model": run.model, "voidfraction": run.void_fraction,
           "two_way": run.two_way,
           "buoyancy": run.buoyancy, "vcell_over_vp": run.ratio, "position": run.position,
           "smoothing": run.smoothing,
           "correction": run.correction, "alpha_p": float(r[w, 4].mean()) if reached else nan,
           "u_self": float(r[w, 5].mean()) if reached else nan,
           "v_sim": v_sim, "v_ref": v_ref, "rel_err": v_sim / v_ref - 1.0,
           "terminal": bool(reached and abs(second.mean() - first.mean()) < 0.005 * v_sim),
           # bandwidth b = 2 d (_write_case); the gate is the physical configuration without smoothing
           "gated": run.void_fraction == "diffusion" and run.correction and run.buoyancy and not run.smoothing,
           "n_cells": g["n"] * g["n"] * g["nz"], "wall_s": wall,
           "f_z": float(r[w, 3].mean()) if reached else nan, "width_d": run.width_d}
    return row, r


def _plot(traces: dict, out: Path) -> Path:
    """v(z) per diameter (up to four panels) with the single-particle ODE of each drag law and buoyancy state."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    ds = sorted({run.d for run in traces})[:4]
    fig, axes = plt.subplots(1, max(2, len(ds)), figsize=(5.5 * max(2, len(ds)), 4.2), squeeze=False)
    for ax, d in zip(axes[0], ds):
        for drag, buoy in sorted({(run.drag, run.buoyancy) for run in traces if run.d == d}):
            ode = settle(drag, d, fraction=0.995, buoyancy=buoy)
            ax.plot(np.array(ode.z) / d, ode.v, "k-", lw=2,
                    label=f"ODE ({drag}, α_f = 1{'' if buoy else ', no buoyancy'})")
        for run, r in traces.items():
            if run.d != d:
                continue
            ax.plot((r[0, 1] - r[:, 1]) / d, -r[:, 2], lw=1,
                    label=f"V_cell/V_p = {run.ratio:g}, {run.position} ({run.drag})")
        ax.set_xlabel("fall distance / d_p")
        ax.set_ylabel("settling velocity [m/s]")
        ax.set_title(f"d_p = {d * 1e3:g} mm")
        if sum(run.d == d for run in traces) <= 12:
            ax.legend(fontsize=7)
    fig.tight_layout()
    path = out / "settling_v_z.png"
    fig.savefig(path, dpi=120)
    plt.close(fig)
    return path


def plot_vs_d(rows: list[dict], out: Path) -> Path:
    """v_s against d: the runs (one marker per row, grouped by model/correction/coupling) on the reference curves
    of docs/settling.md §6 (Stokes, Gibbs, Zanke as printed, Soulsby, Dietrich) and the isolated-sphere
    Schiller–Naumann terminal velocity (docs/settling.md §6)."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from grainflow.validate.references import REFERENCES

    d = np.geomspace(0.1e-3, 7e-3, 80)
    fig, ax = plt.subplots(figsize=(7, 5))
    for name, f in REFERENCES.items():
        ax.plot(d * 1e3, [f(x) for x in d], lw=1, label=name)
    ax.plot(d * 1e3, [terminal_velocity("schiller_naumann", x, rho_p=RHO_P, rho_f=RHO_F, nu_f=NU_F, g=G)
                      for x in d], "k--", lw=1.5, label="isolated sphere, Schiller–Naumann (docs/settling.md §6)")
    groups: dict = {}
    for r in rows:
        key = (f"{r['model']}, {r['voidfraction']}, {'corr' if str(r['correction']) == 'True' else 'no corr'}, "
               f"{'2-way' if str(r.get('two_way', True)) == 'True' else '1-way'}"
               f"{'' if str(r.get('buoyancy', True)) == 'True' else ', NO buoyancy, ' + str(r['drag'])}")
        groups.setdefault(key, []).append((float(r["d_mm"]), float(r["v_sim"])))
    for (key, pts), mk in zip(sorted(groups.items()), "os^vDx+*<>"):
        ax.plot([p[0] for p in pts], [p[1] for p in pts], mk, ms=4, fillstyle="none", label=key)
    ax.set_xscale("log")
    ax.set_yscale("log")
    ax.set_ylim(3e-3, 1.0)
    ax.set_xlabel("d_p [mm]")
    ax.set_ylabel("v_s [m/s]")
    ax.legend(fontsize=7)
    fig.tight_layout()
    path = Path(out) / "settling_vs_d.png"
    fig.savefig(path, dpi=120)
    plt.close(fig)
    return path


def run_matrix(runs: list[SettlingRun], out: Path, log=print, resume: bool = False) -> dict:
    """Run every case of ``runs`` under ``out``; writes ``out/settling.csv`` (rewritten after every run, so an
    interrupted matrix keeps its finished rows), ``out/settling_v_z.png``, ``out/settling_vs_d.png`` and, when
    legacy rows (no buoyancy, divided) are present, ``out/settling_legacy.md``. Each run also leaves
    ``runs/<name>/trace.csv`` and ``row.json``; with ``resume`` a run that has both is read back, not rerun."""
    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    rows, traces = [], {}
    for run in runs:
        folder = out / "runs" / run.name
        if resume and (folder / "row.json").exists() and (folder / "trace.csv").exists():
            row = json.loads((folder / "row.json").read_text())
            r = np.loadtxt(folder / "trace.csv", delimiter=",", skiprows=1, ndmin=2)
            log(f"{run.name}: read back (resume)")
        else:
            row, r = run_one(run, folder)
            np.savetxt(folder / "trace.csv", r, delimiter=",", header="t_s,z_m,vz_m_s,Fz_N,alpha_p,uz_m_s",
                       comments="")
            (folder / "row.json").write_text(json.dumps(row, indent=1))
            log(f"{run.name}: v_sim = {row['v_sim']:.5f} m/s, v_ref = {row['v_ref']:.5f} m/s, "
                f"error {100 * row['rel_err']:+.2f} %, alpha_p = {row['alpha_p']:.4f}, "
                f"u_self = {row['u_self']:+.2e} m/s{'' if row['terminal'] else ' (NOT TERMINAL)'} "
                f"[{row['wall_s']:.1f} s]")
        rows.append(row)
        traces[run] = r
        write_rows_csv(rows, out / "settling.csv", COLUMNS)
    res = {"csv": out / "settling.csv", "plot": _plot(traces, out), "plot_vs_d": plot_vs_d(rows, out),
           "rows": rows}
    if any(not r["buoyancy"] and r["voidfraction"] == "divided" for r in rows):
        from grainflow.validate.settling_legacy import write_legacy_report

        res["legacy_report"] = write_legacy_report(rows, out)
    return res
