"""Liquid fluidisation validation (slow tier, "reported, not gated"): minimum fluidisation velocity
against Ergun and Wen–Yu, hindered settling (bed expansion) against Richardson–Zaki.

Every run is a case file written under ``DIR/runs/<name>/`` and run through :class:`grainflow.Simulation`, the
path of a user's case. Set-up (documented choices; docs/fluidisation.md gives the reasons):

* particles: monodisperse 3 mm glass, Plenker (2020), Table 5.3 Table 5.3 (ρ_p = 2500 kg/m³, E = 2149.4 MPa, ν = 0.3,
  e = 0.98, μ_s = 0.48, μ_r = 0.005, EPSD2); water ρ_f = 1000 kg/m³, ν_f = 1e-6 m²/s (docs/settling.md §1);
  Δt_DEM = 1.5e-6 s = 0.17 Δt_R (docs/theory/integration.md §2.4 asks ≤ 0.2 Δt_R), 50 DEM steps per coupling interval;
* column: laterally periodic (x, y) square of side ``width``, cells ``cells_xy`` × ``cells_xy`` laterally and
  6 mm (2 d) vertically; fluid inlet (uniform superficial velocity U, α_f = 1 there) at z = 0, outlet p = 0 at
  the top; the particles rest on a DEM plane ``floor`` at z_f = 2 cells (12 mm): a wall the fluid does not see,
  i.e. an ideal distributor that holds the particles and leaves the inflow uniform. A DEM lid one cell below
  the outlet keeps particles in the domain (a run whose bed reaches it is flagged ``lid_contact``);
* bed: sedimented once in still water (the "defluidised" packing of experiments) from a random loose
  placement, then every U starts from that packing, so each U is an independent run to a steady state;
* Model A, modified pressure, forces drag + pressure gradient + viscous + Archimedes (the consistent set, spec
  vans.md §3.4), trilinear void fraction and interpolation (the engine defaults; the dissertation's divided void
  fraction makes a packed Model-A bed unstable here, see docs/fluidisation.md), implicit coupling, drag law by
  name.

Measured per run (averages over the steady window, see :func:`run_one` for the criterion): the pressure drop
ΔP = p̄(first layer) − p̄(last layer) of the laterally averaged modified pressure (the inlet layer lies below
the bed and the last layer above it, where the modified pressure is flat), the interior gradient −dp/dz (least
squares over the layers at least d + h/2 inside both bed faces) with the interior mean α_f of those layers, the
bed height H = 2 (⟨z_c⟩ − z_f) (the height of a uniform bed with the same centre of mass) and the bed void
fraction α_f = 1 − N V_p/(A H).
"""

from __future__ import annotations

import json
import math
import shutil
import time
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from grainflow.analysis.fluid_io import read_vtr
from grainflow.analysis.settling_ode import drag_coefficient, terminal_velocity
from grainflow.validate.table import write_rows_csv

__all__ = ["Column", "FluidisationRun", "QUICK", "FULL", "COLUMNS", "FLUIDISATION_DRAG_LAWS", "ergun_gradient",
           "ergun_umf", "wen_yu_umf", "law_superficial_velocity", "law_void_fraction", "rz_exponent",
           "prepare_bed", "run_one", "run_study", "derive_umf", "fit_rz"]

# Plenker (2020), Table 5.3 Table 5.3 (3 mm column) and docs/settling.md §1 (water).
D_P, RHO_P, E_P, NU_P = 3e-3, 2500.0, 2149.4e6, 0.3
RESTITUTION, FRICTION, ROLLING = 0.98, 0.48, 0.005
RHO_F, NU_F, G = 1000.0, 1e-6, 9.81
MU_F = RHO_F * NU_F
DT_DEM, N_COUPLE = 1.5e-6, 50  # 0.17 Δt_R (Δt_R = 8.85e-6 s for 3 mm, docs/theory/integration.md §2.4: ≤ 0.2 Δt_R)
VANS_MODEL, VOID_FRACTION = "A", "trilinear"  # see the module docstring
CELL_Z = 6e-3  # vertical cell size [m] (2 d)
FLOOR_CELLS = 2  # the DEM floor lies this many cells above the inlet face
V_P = math.pi * D_P**3 / 6.0
#: Laws accepted by the study: those with a finite isolated-sphere drag (v_t needed for Richardson–Zaki).
FLUIDISATION_DRAG_LAWS = ("di_felice", "gidaspow", "gidaspow_cfdem", "wen_yu", "koch_hill_cfdem", "beetstra",
                          "schiller_naumann")

COLUMNS = ("drag", "U", "U_over_umf_wy", "n_particles", "width", "H", "H_over_H0", "alpha_f_bed",
           "alpha_f_interior", "dP", "dP_std", "dP_over_W", "support_over_W", "dP_over_H", "ergun_dP_over_H",
           "dpdz_interior",
           "ergun_dpdz_interior", "law_dpdz_interior", "Re_U", "steady", "t_steady", "t_end", "lid_contact",
           "v_p_rms", "wall_s")


@dataclass(frozen=True)
class Column:
    """Geometry and schedule of one study (a quick one or the full one)."""

    n_particles: int  # mobile spheres [-]
    width: float  # side of the periodic square [m]
    cells_xy: int  # cells across it [-]
    n_cells_z: int  # vertical cells (6 mm) from the inlet to the outlet [-]
    U_over_umf: tuple  # superficial velocities as multiples of the Wen–Yu U_mf [-]
    t_min: float  # earliest time the steady test is made [s]
    t_max: float  # the run stops here, steady or not [s]
    window: float  # length of the trend window of the steady test and of the averaging window [s]
    sample: float  # sampling interval of H and ΔP [s]
    settle_max: float  # longest sedimentation of the bed [s]
    steady_tol_H: float = 0.005  # steady when the trend of H over a window is below this fraction of H_0 [-]
    seed: int = 1

    @property
    def height(self) -> float:
        return self.n_cells_z * CELL_Z

    @property
    def z_floor(self) -> float:
        return FLOOR_CELLS * CELL_Z

    @property
    def z_lid(self) -> float:
        return self.height - CELL_Z

    @property
    def area(self) -> float:
        return self.width**2

    @property
    def weight_per_area(self) -> float:
        """Buoyant weight of the bed per unit area, N (ρ_p − ρ_f) V_p g / A [Pa] (the fluidised-bed plateau)."""
        return self.n_particles * (RHO_P - RHO_F) * V_P * G / self.area


#: Quick study (default test tier, ~2 min on one core): 400 spheres in a 6 d square, one fixed and two
#: fluidised points; a shorter window and a looser trend (1 % of H_0) than the full study.
QUICK = Column(400, 18e-3, 2, 24, (0.5, 2.4, 3.2), 0.25, 1.1, 0.15, 0.01, 0.8, 0.01)
#: Full study (slow tier): 2000 spheres in a 10 d square, eight points from 0.3 to 5.5 U_mf (0.58 v_t of
#: Di Felice).
FULL = Column(2000, 30e-3, 3, 44, (0.3, 0.6, 0.85, 1.3, 2.0, 3.0, 4.0, 5.5), 0.3, 2.5, 0.25, 0.01, 1.5)


@dataclass(frozen=True)
class FluidisationRun:
    column: Column
    U: float  # superficial inlet velocity [m/s]
    drag: str = "di_felice"

    @property
    def name(self) -> str:
        return f"{self.drag}_U{self.U * 1e3:.2f}mm_s"


# --- references ---------------------------------------------------------------------------------------------

def archimedes(d: float = D_P) -> float:
    """Ar = ρ_f (ρ_p − ρ_f) g d³/μ_f² [-]."""
    return RHO_F * (RHO_P - RHO_F) * G * d**3 / MU_F**2


def ergun_gradient(U: float, eps: float, d: float = D_P) -> float:
    """Ergun (1952) pressure gradient −dp/dz [Pa/m] of a fixed bed of porosity ``eps`` at superficial U
    (docs/theory/drag.md §5.4, Eq. 2.21): 150 (1−ε)² μ U/(ε³ d²) + 1.75 (1−ε) ρ U²/(ε³ d)."""
    return 150.0 * (1 - eps) ** 2 * MU_F * U / (eps**3 * d * d) + 1.75 * (1 - eps) * RHO_F * U * U / (eps**3 * d)


def ergun_umf(eps: float, d: float = D_P) -> float:
    """U_mf where Ergun's gradient equals the buoyant bed weight per volume (1 − ε)(ρ_p − ρ_f) g [m/s]
    (the quadratic solved in closed form)."""
    a = 1.75 * (1 - eps) * RHO_F / (eps**3 * d)
    b = 150.0 * (1 - eps) ** 2 * MU_F / (eps**3 * d * d)
    c = -(1 - eps) * (RHO_P - RHO_F) * G
    return (-b + math.sqrt(b * b - 4 * a * c)) / (2 * a)


def wen_yu_umf(d: float = D_P) -> float:
    """Wen & Yu (1966) correlation Re_mf = √(33.7² + 0.0408 Ar) − 33.7, U_mf = Re_mf μ_f/(ρ_f d) [m/s]."""
    re = math.sqrt(33.7**2 + 0.0408 * archimedes(d)) - 33.7
    return re * MU_F / (RHO_F * d)


def rz_exponent(re_t: float, kind: str = "richardson_zaki") -> float:
    """Hindered-settling exponent n(Re_t) of U/v_t = α_f^n, wall term d/D = 0 (laterally periodic column).

    ``richardson_zaki`` (1954, the piecewise fit); ``garside_al_dibouni`` (1977): (5.1 − n)/(n − 2.7) =
    0.1 Re_t^0.9; ``rowe`` (1987): n = (4.7 + 0.41 Re_t^0.75)/(1 + 0.175 Re_t^0.75)."""
    if kind == "richardson_zaki":
        if re_t < 0.2:
            return 4.65
        if re_t < 1.0:
            return 4.35 * re_t**-0.03
        if re_t < 500.0:
            return 4.45 * re_t**-0.1
        return 2.39
    if kind == "garside_al_dibouni":
        k = 0.1 * re_t**0.9
        return (5.1 + 2.7 * k) / (1.0 + k)
    if kind == "rowe":
        k = re_t**0.75
        return (4.7 + 0.41 * k) / (1.0 + 0.175 * k)
    raise ValueError(f"kind = {kind!r}: allowed richardson_zaki, garside_al_dibouni, rowe")


def _law_force(law: str, U: float, eps: float) -> float:
    """Drag force on one sphere at rest in a homogeneous bed of void fraction ε at superficial U [N]
    (Model A: F = K_p w with the interstitial slip w = U/ε, docs/theory/drag.md §5.1)."""
    w = U / eps
    return drag_coefficient(law, D_P, w, alpha_f=eps, rho_f=RHO_F, mu_f=MU_F, model="A") * w


def law_gradient(law: str, U: float, eps: float) -> float:
    """−dp/dz [Pa/m] the drag law gives in a homogeneous fixed bed: Model A steady fluid balance
    −α_f dp/dz = β w with β = α_p K_p/V_p (docs/theory/drag.md §5.1), i.e. −dp/dz = (1 − ε) F/(ε V_p)."""
    return (1 - eps) * _law_force(law, U, eps) / (eps * V_P)


def law_superficial_velocity(law: str, eps: float) -> float:
    """Superficial U at which a homogeneous bed of void fraction ε is fluidised under the drag law [m/s].

    In Model A the particle balance F_drag + V_p(−dp/dz) = (ρ_p − ρ_f) V_p g with the fluid balance above gives
    F_drag = ε (ρ_p − ρ_f) V_p g (and −dp/dz = (1 − ε)(ρ_p − ρ_f) g, the plateau). Solved by bisection in
    U."""
    target = eps * (RHO_P - RHO_F) * V_P * G
    lo, hi = 1e-7, 10.0
    for _ in range(200):
        mid = math.sqrt(lo * hi)
        if _law_force(law, mid, eps) < target:
            lo = mid
        else:
            hi = mid
    return math.sqrt(lo * hi)


# --- case files ----------------------------------------------------------------------------------------------

def _case_text(name: str, col: Column, U: float, drag: str, t_end: float, insert: str) -> str:
    return f"""# grainflow validate fluidisation: {name} (written by grainflow.validate.fluidisation)
[simulation]
name = "{name}"
seed = {col.seed}
end_time = {t_end!r}
coupling_interval = {N_COUPLE}
progress = false

[domain]
lo = [0.0, 0.0, 0.0]
hi = [{col.width!r}, {col.width!r}, {col.height!r}]
cells = [{col.cells_xy}, {col.cells_xy}, {col.n_cells_z}]
periodic = [true, true, false]

[dem]
dt = {DT_DEM!r}
rolling_friction = "epsd2"

# Plenker (2020), Table 5.3 Table 5.3, 3 mm; the floor and the lid take the particle values
[[materials]]
name = "glass"
density = {RHO_P!r}
youngs_modulus = {E_P!r}
poisson_ratio = {NU_P!r}

[[material_pairs]]
a = "glass"
b = "glass"
restitution = {RESTITUTION!r}
friction = {FRICTION!r}
rolling_friction = {ROLLING!r}

[[walls]]
kind = "plane"
name = "floor"
material = "glass"
point = [0.0, 0.0, {col.z_floor!r}]
normal = [0.0, 0.0, 1.0]

[[walls]]
kind = "plane"
name = "lid"
material = "glass"
point = [0.0, 0.0, {col.z_lid!r}]
normal = [0.0, 0.0, -1.0]

{insert}
[cfd]
enabled = true
rho_f = {RHO_F!r}
nu_f = {NU_F!r}
vans_model = "{VANS_MODEL}"

[cfd.boundary]
z_lo = {{ kind = "inlet", velocity = [0.0, 0.0, {U!r}] }}
z_hi = {{ kind = "outlet", pressure = 0.0 }}

[coupling]
drag = "{drag}"
void_fraction = "{VOID_FRACTION}"
interpolation = "trilinear"
coupling = "implicit"

[output]
particles = false
fluid = false
"""


def _layers(sim, tmp: Path) -> dict[str, np.ndarray]:
    """Laterally averaged p and α_f per layer (one block: a single piece)."""
    master = Path(sim.engine.write_fluid(str(tmp), "f", 0))
    pieces = sorted(tmp.glob(master.stem + "_b*.vtr"))
    if len(pieces) != 1:
        raise RuntimeError(f"fluidisation: expected one fluid piece in {tmp}, found {len(pieces)}")
    f = read_vtr(pieces[0])
    return {"p": f["p"].mean(axis=(1, 2)), "alpha_f": f["alpha_f"].mean(axis=(1, 2))}


# --- the bed ---------------------------------------------------------------------------------------------------

def prepare_bed(col: Column, folder: Path, drag: str = "di_felice", log=print) -> dict:
    """Sediment ``col.n_particles`` spheres in still water (inlet velocity 0) from a random loose placement
    (solid fraction 0.2) above the floor until the rms sphere speed is below 2 mm/s (< 1 % of v_t) after
    at least 0.2 s; write ``folder/packing.csv`` (x, y, z, radius) and ``folder/packing.json``. Returns the json
    dict (bed height H_0, void fraction α_f0, sedimentation time)."""
    from grainflow.case import load_case
    from grainflow.simulation import Simulation

    folder.mkdir(parents=True, exist_ok=True)
    h_region = col.n_particles * V_P / (0.2 * col.area)
    z0 = col.z_floor + 0.5 * D_P
    if z0 + h_region > col.z_lid - D_P:
        raise ValueError(f"fluidisation: the loose bed ({h_region:.3f} m) does not fit below the lid")
    insert = f"""[[insert]]
name = "bed"
kind = "random"
material = "glass"
diameter = {D_P!r}
count = {col.n_particles}
region = {{ lo = [0.0, 0.0, {z0!r}], hi = [{col.width!r}, {col.width!r}, {z0 + h_region!r}] }}
"""
    path = folder / "case.toml"
    path.write_text(_case_text("sediment", col, 0.0, drag, col.settle_max, insert))
    sim = Simulation(load_case(path), out=folder / "out")
    sim.engine.setup()
    wall0 = time.perf_counter()
    while sim.time < col.settle_max:
        sim.advance(until=sim.time + 0.02)
        v = np.asarray(sim.particles.v)
        vrms = float(np.sqrt((v * v).sum(axis=1).mean()))
        if sim.time >= 0.2 and vrms < 2e-3:
            break
    xr = sim.gather()
    x, r = xr["x"].copy(), xr["radius"]
    x[:, :2] = np.mod(x[:, :2], col.width)  # the DEM wraps lazily: centres may lie just across a periodic side
    with open(folder / "packing.csv", "w") as f:
        f.write("x,y,z,radius\n")
        for p, rr in zip(x, r):
            f.write(f"{float(p[0])!r},{float(p[1])!r},{float(p[2])!r},{float(rr)!r}\n")
    H0 = 2.0 * (float(x[:, 2].mean()) - col.z_floor)
    info = {"n_particles": int(len(r)), "H0": H0, "alpha_f0": 1.0 - len(r) * V_P / (col.area * H0),
            "t_settle": sim.time, "v_rms_end": vrms, "settled": bool(vrms < 2e-3), "drag": drag,
            "wall_s": time.perf_counter() - wall0}
    (folder / "packing.json").write_text(json.dumps(info, indent=1))
    log(f"bed: {info['n_particles']} spheres sedimented in {info['t_settle']:.2f} s: H_0 = {1e3 * H0:.2f} mm, "
        f"alpha_f0 = {info['alpha_f0']:.4f}, v_rms {vrms:.1e} m/s [{info['wall_s']:.0f} s]")
    return info


def _interior_layers(col: Column, H: float) -> np.ndarray:
    """Indices of the layers whose whole cell lies at least d inside both bed faces z_f and z_f + H (the
    dense-bed test's margin, tests/cpp/coupling/test_dense_bed.cpp)."""
    zc = (np.arange(col.n_cells_z) + 0.5) * CELL_Z
    m = 0.5 * CELL_Z + D_P
    return np.nonzero((zc >= col.z_floor + m) & (zc <= col.z_floor + H - m))[0]


def run_one(run: FluidisationRun, folder: Path, packing: Path, H0: float) -> dict:
    """Run one superficial velocity from the packed bed to a statistically steady state.

    Sampling every ``col.sample`` seconds: H = 2 (⟨z_c⟩ − z_f) and ΔP. Steady-state criterion: from
    ``col.t_min`` on, the least-squares trend of H over the last ``col.window`` seconds changes H by less than
    ``col.steady_tol_H`` (full study 0.5 %, quick 1 %) of H_0 across the window, and that of ΔP by less than
    2 % of the buoyant weight per area (a settled fixed bed meets it at once; an expanding bed only when its
    surface has stopped rising). Then H, ΔP, the profiles and the particle rms speed are averaged over a
    further ``col.window`` seconds. A run that is not steady by ``col.t_max`` is averaged over its last window
    and flagged ``steady = False``."""
    from grainflow.case import load_case
    from grainflow.simulation import Simulation

    col = run.column
    folder.mkdir(parents=True, exist_ok=True)
    shutil.copyfile(packing, folder / "packing.csv")
    insert = '[[insert]]\nname = "bed"\nkind = "file"\nfile = "packing.csv"\nmaterial = "glass"\n'
    path = folder / "case.toml"
    path.write_text(_case_text(run.name, col, run.U, run.drag, col.t_max, insert))
    sim = Simulation(load_case(path), out=folder / "out")
    sim.engine.setup()
    tmp = folder / "fluid_samples"
    W = col.weight_per_area
    m_g = col.n_particles * RHO_P * V_P * G  # weight of the spheres [N]
    trace = []  # t, H, dP, lid contacts, v rms, wall support
    prof_p, prof_a = [], []
    t_steady = None
    wall0 = time.perf_counter()
    n_win = max(3, int(round(col.window / col.sample)))
    while sim.time < col.t_max - 1e-12:
        sim.advance(until=sim.time + col.sample)
        x = np.asarray(sim.particles.x)
        v = np.asarray(sim.particles.v)
        lay = _layers(sim, tmp)
        H = 2.0 * (float(x[:, 2].mean()) - col.z_floor)
        dP = float(lay["p"][0] - lay["p"][-1])
        lid = int(np.sum(x[:, 2] > col.z_lid - 0.5 * D_P * 1.001))
        # what the floor (and lid) carry: weight minus the fluid force held over the interval (f_ext), over W
        support = (m_g - float(np.asarray(sim.particles.f_ext)[:, 2].sum())) / (W * col.area)
        trace.append((sim.time, H, dP, lid, float(np.sqrt((v * v).sum(axis=1).mean())), support))
        if t_steady is not None:
            prof_p.append(lay["p"])
            prof_a.append(lay["alpha_f"])
            if sim.time >= t_steady + col.window - 1e-12:
                break
        elif sim.time >= col.t_min - 1e-12 and len(trace) >= n_win:
            tr = np.array(trace[-n_win:])
            sH = np.polyfit(tr[:, 0], tr[:, 1], 1)[0] * col.window
            sP = np.polyfit(tr[:, 0], tr[:, 2], 1)[0] * col.window
            if abs(sH) < col.steady_tol_H * H0 and abs(sP) < 0.02 * W:
                t_steady = sim.time
    wall = time.perf_counter() - wall0
    shutil.rmtree(tmp, ignore_errors=True)
    tr = np.array(trace)
    steady = t_steady is not None and len(prof_p) >= n_win - 1
    if steady:
        avg = tr[tr[:, 0] > t_steady + 1e-12]
    else:  # not steady: the last window, profiles of the last sample only
        avg = tr[-n_win:]
        prof_p, prof_a = [lay["p"]], [lay["alpha_f"]]
    np.savetxt(folder / "trace.csv", tr, delimiter=",", header="t_s,H_m,dP_Pa,lid_contacts,v_rms_m_s,support_W",
               comments="")
    H = float(avg[:, 1].mean())
    dP = float(avg[:, 2].mean())
    p = np.mean(prof_p, axis=0)
    a = np.mean(prof_a, axis=0)
    layers = _interior_layers(col, H)
    zc = (np.arange(col.n_cells_z) + 0.5) * CELL_Z
    nan = float("nan")
    if len(layers) >= 2:
        dpdz = float(-np.polyfit(zc[layers], p[layers], 1)[0])
        a_in = float(a[layers].mean())
    else:
        dpdz, a_in = nan, nan
    eps = 1.0 - col.n_particles * V_P / (col.area * H)
    return {"drag": run.drag, "U": run.U, "U_over_umf_wy": run.U / wen_yu_umf(), "n_particles": col.n_particles,
            "width": col.width, "H": H, "H_over_H0": H / H0, "alpha_f_bed": eps, "alpha_f_interior": a_in,
            "dP": dP, "dP_std": float(avg[:, 2].std()), "dP_over_W": dP / W,
            "support_over_W": float(avg[:, 5].mean()), "dP_over_H": dP / H,
            "ergun_dP_over_H": ergun_gradient(run.U, eps), "dpdz_interior": dpdz,
            "ergun_dpdz_interior": ergun_gradient(run.U, a_in) if a_in == a_in else nan,
            "law_dpdz_interior": law_gradient(run.drag, run.U, a_in) if a_in == a_in else nan,
            "Re_U": RHO_F * run.U * D_P / MU_F, "steady": steady,
            "t_steady": t_steady if t_steady is not None else nan, "t_end": sim.time,
            "lid_contact": bool(tr[:, 3].max() > 0), "v_p_rms": float(avg[:, 4].mean()), "wall_s": wall}, \
        {"z": zc, "p": p, "alpha_f": a}


# --- analysis -------------------------------------------------------------------------------------------------

def _true(v) -> bool:
    return v is True or v == "True"


def _fixed_and_fluidised(rows: list[dict]) -> tuple[list[dict], list[dict]]:
    """Fixed-bed points: ΔP below 85 % of the buoyant weight per area and no expansion (H/H_0 < 1.01);
    fluidised points: ΔP at least 90 % of it and the bed expanded by at least 5 %. Points in between
    (incipient fluidisation, a lifted plug) are used by neither branch, nor are runs that did not reach the
    steady state or whose spheres touched the lid (their H and ΔP are not those of a free steady bed)."""
    ok = [r for r in rows if _true(r["steady"]) and not _true(r["lid_contact"])]
    fixed = [r for r in ok if r["dP_over_W"] < 0.85 and r["H_over_H0"] < 1.01]
    flu = [r for r in ok if r["dP_over_W"] >= 0.9 and r["H_over_H0"] >= 1.05]
    return fixed, flu


def derive_umf(rows: list[dict], alpha_f0: float) -> dict:
    """U_mf from the measured ΔP(U) as experimentalists do: the fixed-bed branch ΔP = aU + bU² (least squares
    through the origin; with a single fixed point, Ergun's shape scaled to it) meets the plateau, the mean ΔP of
    the fluidised points. Compared with Ergun at the packed void fraction α_f0 and with Wen–Yu."""
    fixed, flu = _fixed_and_fluidised(rows)
    nan = float("nan")
    res = {"n_fixed": len(fixed), "n_fluidised": len(flu), "alpha_f0": alpha_f0, "umf_ergun": ergun_umf(alpha_f0),
           "umf_wen_yu": wen_yu_umf(), "umf_measured": nan, "plateau_over_W": nan, "a": nan, "b": nan}
    if not fixed or not flu:
        return res
    U = np.array([r["U"] for r in fixed])
    P = np.array([r["dP"] for r in fixed])
    if len(fixed) >= 2:
        (a, b), *_ = np.linalg.lstsq(np.column_stack([U, U * U]), P, rcond=None)
    else:
        e = ergun_gradient(U[0], alpha_f0)
        lin = 150.0 * (1 - alpha_f0) ** 2 * MU_F / (alpha_f0**3 * D_P**2)
        a, b = P[0] / e * lin, P[0] / e * (e / U[0] - lin) / U[0]
    plateau = float(np.mean([r["dP"] for r in flu]))
    W = plateau / float(np.mean([r["dP_over_W"] for r in flu]))
    umf = (-a + math.sqrt(a * a + 4 * b * plateau)) / (2 * b) if b > 0 else plateau / a
    res.update({"umf_measured": umf, "plateau_over_W": plateau / W, "a": float(a), "b": float(b),
                "plateau_Pa": plateau, "W_Pa": W})
    return res


def fit_rz(rows: list[dict], drag: str) -> dict:
    """Richardson–Zaki fit of the fluidised points: n from ln(U/v_t) = n ln α_f (U_i = v_t, wall term d/D = 0
    in a periodic column), and the free fit ln U = ln U_i + n ln α_f; v_t is the drag law's isolated-sphere
    terminal velocity with buoyancy (same law). The law's own n comes from the homogeneous-bed balance
    (:func:`law_superficial_velocity`) at the same α_f."""
    _, flu = _fixed_and_fluidised(rows)
    v_t = terminal_velocity(drag, D_P, rho_p=RHO_P, rho_f=RHO_F, nu_f=NU_F, g=G)
    re_t = v_t * D_P / NU_F
    res = {"v_t": v_t, "Re_t": re_t, "n_points": len(flu), "n_rz": rz_exponent(re_t),
           "n_gad": rz_exponent(re_t, "garside_al_dibouni"), "n_rowe": rz_exponent(re_t, "rowe"),
           "n_fit": float("nan"), "n_free": float("nan"), "Ui_over_vt": float("nan"), "n_law": float("nan")}
    if len(flu) < 1:
        return res
    la = np.log([r["alpha_f_bed"] for r in flu])
    lu = np.log([r["U"] / v_t for r in flu])
    res["n_fit"] = float((la * lu).sum() / (la * la).sum())
    ul = np.log([law_superficial_velocity(drag, r["alpha_f_bed"]) / v_t for r in flu])
    res["n_law"] = float((la * ul).sum() / (la * la).sum())
    if len(flu) >= 3 and np.ptp(la) > 0.02:
        n, c = np.polyfit(la, lu, 1)
        res["n_free"], res["Ui_over_vt"] = float(n), float(math.exp(c))
    return res


# --- the study ------------------------------------------------------------------------------------------------

def _plot(rows: list[dict], col: Column, bed: dict, umf: dict, rz: dict, out: Path) -> list[Path]:
    """ΔP/L against U with the Ergun line (packed α_f0) and the weight plateau; α_f against U with the drag
    law's homogeneous-bed curve and Richardson–Zaki (n of Richardson & Zaki, Garside & Al-Dibouni, Rowe)."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    paths = []
    drags = sorted({r["drag"] for r in rows})
    U_max = max(r["U"] for r in rows)
    Us = np.linspace(1e-4, 1.1 * U_max, 200)
    fig, ax = plt.subplots(figsize=(7, 5))
    H0, a0 = bed["H0"], bed["alpha_f0"]
    ax.plot(Us, [min(ergun_gradient(u, a0), 1e9) for u in Us], "k--", lw=1,
            label=f"Ergun, fixed bed at α_f0 = {a0:.3f}")
    ax.axhline(col.weight_per_area / H0, color="k", lw=1, label="buoyant weight / (A H_0)")
    for drag, mk in zip(drags, "os^v"):
        rr = [r for r in rows if r["drag"] == drag]
        ax.plot([r["U"] for r in rr], [r["dP"] / H0 for r in rr], mk, label=f"ΔP/H_0, {drag}")
        u = umf.get(drag, {}).get("umf_measured", float("nan"))
        if u == u:
            f = umf[drag]
            ub = np.linspace(0.0, u, 50)
            ax.plot(ub, (f["a"] * ub + f["b"] * ub * ub) / H0, ":", lw=1.5,
                    label=f"fixed-bed branch aU + bU² fitted ({drag})")
            ax.axvline(u, ls=":", lw=1, label=f"U_mf measured ({drag}) = {1e3 * u:.1f} mm/s")
    ax.axvline(wen_yu_umf(), color="g", ls="-.", lw=1, label=f"U_mf Wen–Yu = {1e3 * wen_yu_umf():.1f} mm/s")
    ax.axvline(ergun_umf(a0), color="r", ls="-.", lw=1, label=f"U_mf Ergun (α_f0) = {1e3 * ergun_umf(a0):.1f} mm/s")
    ax.set_xlim(0, 1.1 * U_max)
    ax.set_ylim(0, 1.6 * col.weight_per_area / H0)
    ax.set_xlabel("superficial velocity U [m/s]")
    ax.set_ylabel("ΔP / H_0 [Pa/m]")
    ax.legend(fontsize=7)
    fig.tight_layout()
    paths.append(out / "fluidisation_dp.png")
    fig.savefig(paths[-1], dpi=120)
    plt.close(fig)

    fig, ax = plt.subplots(figsize=(7, 5))
    alphas = np.linspace(a0, 0.95, 60)
    for drag, mk in zip(drags, "os^v"):
        rr = [r for r in rows if r["drag"] == drag]
        ax.plot([r["U"] for r in rr], [r["alpha_f_bed"] for r in rr], mk, label=f"bed α_f = 1 − N V_p/(A H), {drag}")
        f = rz.get(drag)
        if f is None:
            continue
        ax.plot([law_superficial_velocity(drag, a) for a in alphas], alphas, "-", lw=1,
                label=f"homogeneous bed under {drag}")
        for key, ls, lab in (("n_rz", "--", "Richardson–Zaki"), ("n_gad", ":", "Garside & Al-Dibouni"),
                             ("n_rowe", "-.", "Rowe")):
            ax.plot(f["v_t"] * alphas ** f[key], alphas, ls, lw=1,
                    label=f"{lab}: n = {f[key]:.2f} (Re_t = {f['Re_t']:.0f}, v_t of {drag})")
    ax.set_xlim(0, 1.1 * U_max)
    ax.set_xlabel("superficial velocity U [m/s]")
    ax.set_ylabel("bed void fraction α_f [-]")
    ax.legend(fontsize=7)
    fig.tight_layout()
    paths.append(out / "fluidisation_expansion.png")
    fig.savefig(paths[-1], dpi=120)
    plt.close(fig)
    return paths


def law_void_fraction(law: str, U: float, lo: float = 0.3) -> float:
    """Void fraction of the homogeneous bed the drag law fluidises at superficial U (the inverse of
    :func:`law_superficial_velocity`, by bisection on [lo, 1]); nan below the law's U at ``lo``."""
    if law_superficial_velocity(law, lo) > U:
        return float("nan")
    a, b = lo, 1.0
    for _ in range(60):
        m = 0.5 * (a + b)
        if law_superficial_velocity(law, m) < U:
            a = m
        else:
            b = m
    return 0.5 * (a + b)


def _law_alpha_text(law: str, U: float, alpha_f0: float) -> str:
    a = law_void_fraction(law, U)
    return f"{a:.4f}" if a == a and a >= alpha_f0 else "– (packed)"


def _pct(a: float, b: float) -> str:
    return f"{100.0 * (a / b - 1.0):+.1f} %" if a == a and b == b and b != 0 else "n/a"


def _summary(rows: list[dict], col: Column, bed: dict, umf: dict, rz: dict, out: Path, quick: bool) -> Path:
    L = [f"# grainflow validate fluidisation{' --quick' if quick else ''}", "",
         f"Written {time.strftime('%Y-%m-%d %H:%M UTC', time.gmtime())} by grainflow.validate.fluidisation. "
         "Reported, not gated (slow tier). Set-up and equations: docs/fluidisation.md.", "",
         f"* column: {col.n_particles} glass spheres d = {1e3 * D_P:g} mm, periodic {1e3 * col.width:g} mm square, "
         f"cells {col.cells_xy} x {col.cells_xy} x {col.n_cells_z} ({1e3 * col.width / col.cells_xy:g} x "
         f"{1e3 * col.width / col.cells_xy:g} x {1e3 * CELL_Z:g} mm), Model {VANS_MODEL}, {VOID_FRACTION} void "
         "fraction, water",
         f"* packed bed (sedimented in still water, {bed['t_settle']:.2f} s): H_0 = {1e3 * bed['H0']:.2f} mm, "
         f"α_f0 = {bed['alpha_f0']:.4f}; buoyant weight per area W/A = {col.weight_per_area:.2f} Pa",
         f"* Ar = {archimedes():.4g}; Wen–Yu U_mf = {1e3 * wen_yu_umf():.2f} mm/s; "
         f"Ergun U_mf at α_f0 = {1e3 * ergun_umf(bed['alpha_f0']):.2f} mm/s", "",
         "## Runs", "",
         "| drag | U [mm/s] | U/U_mf,WY | steady (t) | H/H_0 | α_f bed | law's homogeneous α_f | ΔP/(W/A) "
         "| floor support/W | sum − 1 | −dp/dz interior / Ergun(α_f interior) | ΔP/H / Ergun(α_f bed) | lid |",
         "|---|---|---|---|---|---|---|---|---|---|---|---|---|"]
    for r in rows:
        st = f"yes ({r['t_steady']:.2f} s)" if r["steady"] else f"NO (t_end {r['t_end']:.2f} s)"
        fixed = r["dP_over_W"] < 0.85 and r["H_over_H0"] < 1.01
        L.append(f"| {r['drag']} | {1e3 * r['U']:.2f} | {r['U_over_umf_wy']:.2f} | {st} | {r['H_over_H0']:.3f} | "
                 f"{r['alpha_f_bed']:.4f} | {_law_alpha_text(r['drag'], r['U'], bed['alpha_f0'])} | "
                 f"{r['dP_over_W']:.4f} ± {r['dP_std'] / col.weight_per_area:.4f} | "
                 + (f"{r['support_over_W']:.4f} | {r['dP_over_W'] + r['support_over_W'] - 1:+.4f} | "
                    if r.get("support_over_W") not in (None, "") else "n/a | n/a | ")
                 + (f"{_pct(r['dpdz_interior'], r['ergun_dpdz_interior'])} | "
                    f"{_pct(r['dP_over_H'], r['ergun_dP_over_H'])}"
                    if fixed else "– | –") + f" | {'yes' if r['lid_contact'] else 'no'} |")
    L += ["", "(± : standard deviation of the samples in the averaging window, over W/A. Floor support: the weight "
          "of the spheres minus the fluid force on them, i.e. what the floor carries, over the buoyant weight W; "
          "ΔP/(W/A) + support/W = 1 is the momentum balance of the column.)", "",
          "## Minimum fluidisation velocity", "",
          "| drag | fixed / fluidised points | plateau ΔP/(W/A) | U_mf measured [mm/s] | vs Ergun (α_f0) "
          "| vs Wen–Yu "
          "| drag law's own U_mf at α_f0 [mm/s] | measured vs law |",
          "|---|---|---|---|---|---|---|---|"]
    for drag, u in umf.items():
        own = law_superficial_velocity(drag, bed["alpha_f0"])
        L.append(f"| {drag} | {u['n_fixed']} / {u['n_fluidised']} | {u['plateau_over_W']:.4f} | "
                 f"{1e3 * u['umf_measured']:.2f} | {_pct(u['umf_measured'], u['umf_ergun'])} | "
                 f"{_pct(u['umf_measured'], u['umf_wen_yu'])} | {1e3 * own:.2f} | {_pct(u['umf_measured'], own)} |")
    L += ["", "## Bed expansion and Richardson–Zaki", "",
          "| drag | v_t [m/s] | Re_t | points | n fitted (U_i = v_t) | n free fit (U_i/v_t) | drag law's own n "
          "| RZ (1954) | Garside & Al-Dibouni | Rowe (1987) | fitted vs RZ | vs G&AD | vs Rowe |",
          "|---|---|---|---|---|---|---|---|---|---|---|---|---|"]
    for drag, f in rz.items():
        L.append(f"| {drag} | {f['v_t']:.4f} | {f['Re_t']:.0f} | {f['n_points']} | {f['n_fit']:.3f} | "
                 f"{f['n_free']:.3f} ({f['Ui_over_vt']:.3f}) | {f['n_law']:.3f} | {f['n_rz']:.3f} | {f['n_gad']:.3f} | "
                 f"{f['n_rowe']:.3f} | {_pct(f['n_fit'], f['n_rz'])} | {_pct(f['n_fit'], f['n_gad'])} | "
                 f"{_pct(f['n_fit'], f['n_rowe'])} |")
    L += ["", "Verdicts are written by hand in docs/fluidisation.md from these numbers; nothing here is gated."]
    path = out / "fluidisation.md"
    path.write_text("\n".join(L) + "\n")
    return path


def run_study(col: Column, drags: tuple, out: Path, *, quick: bool = False, log=print, resume: bool = False) -> dict:
    """Sediment the bed once, run every U of ``col`` for every drag law, write ``out/fluidisation.csv``
    (rewritten after each run), ``out/fluidisation_dp.png``, ``out/fluidisation_expansion.png``,
    ``out/fluidisation.md``; each run leaves ``runs/<name>/`` (case, trace.csv, row.json, profile.csv). With
    ``resume`` a finished run (row.json present) and the bed (packing.json) are read back, not rerun."""
    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    for drag in drags:
        if drag not in FLUIDISATION_DRAG_LAWS:
            raise ValueError(f"drag = {drag!r} is out of range: allowed one of {', '.join(FLUIDISATION_DRAG_LAWS)}")
    bed_dir = out / "bed"
    if resume and (bed_dir / "packing.json").exists():
        bed = json.loads((bed_dir / "packing.json").read_text())
    else:
        bed = prepare_bed(col, bed_dir, drags[0], log=log)
    rows = []
    for drag in drags:
        for f in col.U_over_umf:
            run = FluidisationRun(col, f * wen_yu_umf(), drag)
            folder = out / "runs" / run.name
            if resume and (folder / "row.json").exists():
                row = json.loads((folder / "row.json").read_text())
                log(f"{run.name}: read back (resume)")
            else:
                row, prof = run_one(run, folder, bed_dir / "packing.csv", bed["H0"])
                (folder / "row.json").write_text(json.dumps(row, indent=1))
                np.savetxt(folder / "profile.csv", np.column_stack([prof["z"], prof["p"], prof["alpha_f"]]),
                           delimiter=",", header="z_m,p_Pa,alpha_f", comments="")
                log(f"{run.name}: U/U_mf,WY = {row['U_over_umf_wy']:.2f}, H/H0 = {row['H_over_H0']:.3f}, "
                    f"alpha_f = {row['alpha_f_bed']:.4f}, dP/(W/A) = {row['dP_over_W']:.4f}, "
                    f"-dp/dz int / Ergun = {row['dpdz_interior'] / row['ergun_dpdz_interior']:.4f}"
                    f"{'' if row['steady'] else ' (NOT STEADY)'}{' (LID)' if row['lid_contact'] else ''} "
                    f"[{row['wall_s']:.0f} s]")
            rows.append(row)
            write_rows_csv(rows, out / "fluidisation.csv", COLUMNS)
    umf = {d: derive_umf([r for r in rows if r["drag"] == d], bed["alpha_f0"]) for d in drags}
    rz = {d: fit_rz([r for r in rows if r["drag"] == d], d) for d in drags}
    (out / "fluidisation.json").write_text(json.dumps({"bed": bed, "umf": umf, "rz": rz}, indent=1))
    plots = _plot(rows, col, bed, umf, rz, out)
    return {"csv": out / "fluidisation.csv", "plots": plots, "summary": _summary(rows, col, bed, umf, rz, out, quick),
            "rows": rows, "bed": bed, "umf": umf, "rz": rz}
