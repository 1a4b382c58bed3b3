#!/usr/bin/env python3
"""Small fast column collapse in grainflow and in LIGGGHTS 3.8, from the same packings (the cross-check).

Steps (each a sub-command; ``all`` runs them in order):

``packings``   build the packings with grainflow (random insertion + settling behind the closed gate, one per
               seed: 1-5 for the first study, 6-9 added later) and write each as a grainflow CSV under
               tests/data/liggghts_collapse/packings/
``liggghts``   collapse each packing in LIGGGHTS (in.collapse.template, data file and gate STL written to the
               work folder), dumping particles at the output times
``grainflow``  collapse each packing in grainflow (case written from :func:`case_toml`), same output times
``extend``     continue both codes' runs from their final state (checkpoint / restart.end) to a later --t-end
``rolling``    isolated spheres rolling on the frozen layer, the same start in both codes (rolling_check)
``bouncing``   the same spheres hopping along the frozen layer (launched upwards, no spin; rolling_check)
``forces``     force-by-force check of walls and gate: both codes' forces on every particle, first 460 steps
``sensitivity`` early divergence yardsticks on packing 1: grainflow twin run (1e-15 m), mu_w - 1 %, e = 0.97
``reduce``     apply the same analysis functions (grainflow.analysis.collapse) to both codes' frames and write
               tests/data/liggghts_collapse/reference.json and early_seed1.npz
``split``      where the translational KE sits at 0.300-0.335 s (bulk / sheet ahead of the tip), per seed and code
``report``     print the results tables of docs/collapse-liggghts.md from reference.json, with the KE criterion
               on the first 5 seeds and on all, the Welch t per grid time and a permutation test (ke_statistics)

Run: ``PYTHONPATH=python .venv/bin/python tests/reference/liggghts_collapse/generate.py all`` (the 0.5 s study,
about 40 min of one core here), or step by step with ``--t-end`` (the committed reference: ``liggghts`` and
``grainflow`` with --t-end 1.0, ``extend`` and ``reduce`` with --t-end 1.3; docs/collapse-liggghts.md);
``--work DIR`` sets the scratch folder, default /tmp/gf_liggghts_collapse; ``--seeds 1 2`` restricts the seeds.
Long runs under ``nice -n 10``, at most two at a time on this 2-core machine.
SI units throughout; the set-up is described in docs/collapse-liggghts.md.
"""

from __future__ import annotations

import argparse
import itertools
import json
import math
import os
import subprocess
import sys
import time
from pathlib import Path

import numpy as np

HERE = Path(__file__).resolve().parent
ROOT = HERE.parents[2]
DATA = ROOT / "tests" / "data" / "liggghts_collapse"
# GF_PYTHON: another copy of python/ (for instance a snapshot taken before hours of runs, so that a rebuild of the
# engine in the working tree cannot reach running processes); default the working tree's.
sys.path.insert(0, os.environ.get("GF_PYTHON", str(ROOT / "python")))

from grainflow.analysis import collapse as C  # noqa: E402
from grainflow.analysis.collapse_setup import fixed_layer_positions  # noqa: E402

# --- the set-up (docs/collapse-liggghts.md) ----------------------------------------------------------------
D_P = 0.003                 # particle diameter [m] (docs/collapse.md §3, 3 mm)
R_P = 0.5 * D_P             # radius [m]
RHO = 2500.0                # particle density [kg/m^3]
E_Y = 2149.4e6              # Young's modulus of glass and of the walls [Pa] (Table 5.3; walls = particles, §6.1)
NU = 0.3                    # Poisson ratio [-]
E_REST = 0.98               # restitution, all pairs [-] (fast dry set, docs/collapse.md §3)
MU_PP = 0.48                # sliding friction particle-particle [-]
MU_PW = 0.5                 # sliding friction particle-wall [-] (fast dry, final set, docs/collapse.md §3)
MU_R = 0.007                # rolling friction, particle-particle and particle-wall [-] (docs/collapse.md §3, docs/collapse.md §3)
LENGTH = 0.25               # tank length L [m]: the tests' 25 cm (at 12.5 cm the front reached the far wall)
WIDTH = 0.027               # periodic slice W = 9 d [m] (near the 10 d rule of docs/collapse.md §4)
TOP = 0.125                 # closed top [m]
X0 = 0.031                  # gate position = column length [m] (collapse_fast_3mm_small: X0, H0 halved)
H0 = 1.7 * X0               # nominal column height above the layer [m] (a = 1.7)
Z_EDGE = 1.5 * D_P          # lower edge of the gate [m] (on top of the fixed layer, as the shipped cases)
V_GATE = 0.8                # constant lift speed [m/s] (the plateau of the fast gate law, docs/collapse.md §5)
T_START = 1e-30             # start of the lift in grainflow [s] (see case_toml; t - T_START == t for t >= DT)
V_TRIGGER = 0.802           # speed of LIGGGHTS' rebuild-trigger mesh [m/s] (see write_gate_stl, README G2)
# Top of the LIGGGHTS box [m]: it must hold the lifted gate and trigger mesh to the end (the trigger's top is at
# TOP + 0.01 + V_TRIGGER t: t_end <= 2.8 s). 2.4 = 4 x the 0.6 m of the 0.5 s study: the neighbour and sort bins
# in z keep their size and order, and 3000 steps of packing 1 gave bitwise the same particles with both boxes.
BOX_TOP = 2.4
DT = 1e-6                   # DEM step [s] (docs/collapse.md §3; 0.56 of 0.2 Rayleigh time)
SKIN = 0.5 * R_P            # neighbour skin [m] (both codes)
T_SETTLE = 0.3              # settling time of the packings [s]
T_END = 0.5                 # collapse duration after the gate starts [s] (default; --t-end sets it, see set_t_end)
REST_FRACTION = 1e-3        # "at rest": total KE of the mobile particles below this fraction of its peak [-]
SEEDS = tuple(range(1, 10))  # the committed seeds: 1-5 the first study, 6-9 added later with the same procedure
N_COLUMN = int(round(0.6 * X0 * WIDTH * H0 / (math.pi / 6 * D_P**3)))  # phi = 0.6 of X0 W H0
EARLY_END = 0.050           # fine output until this time [s]
EARLY_EVERY = 0.001         # fine output interval [s]
LATE_EVERY = 0.005          # output interval afterwards [s]
KE_EVERY = 100              # steps between kinetic-energy samples (both codes) [-]
RUNOUT_WINDOW = 0.05        # the run-out is also given as the median tip over the last 50 ms [s]


def set_t_end(t_end: float) -> None:
    """Collapse duration of this process's runs and reduction [s] (the output grid follows it)."""
    global T_END
    if not (0.0 < t_end <= (BOX_TOP - TOP - 0.015) / V_TRIGGER):
        raise ValueError(f"t_end = {t_end} s outside (0, {(BOX_TOP - TOP - 0.015) / V_TRIGGER:.2f}] s "
                         "(the LIGGGHTS box holds the lifted meshes that long)")
    T_END = float(t_end)


def output_steps() -> list[int]:
    """DEM steps at which both codes write particles (fine early, coarse later)."""
    early = int(round(EARLY_END / DT))
    n_end = int(round(T_END / DT))
    s = list(range(0, early, int(round(EARLY_EVERY / DT))))
    s += list(range(early, n_end + 1, int(round(LATE_EVERY / DT))))
    return [k for k in s if k <= n_end]


def case_toml(*, kind: str, seed: int, layer_csv: str, column_csv: str | None = None, mu_pw: float = MU_PW,
              e_rest: float = E_REST) -> str:
    """grainflow case text: ``settle`` (random insertion behind the closed gate) or ``collapse`` (from files)."""
    # The lift starts at T_START, an instant (1e-30 s) after t = 0: the set-up force evaluation (t = 0) sees the gate
    # at rest, as LIGGGHTS' fix move/mesh does (it gives the mesh its velocity from the first step on; README G1).
    gate_motion = (f"motion = {{ kind = \"polynomial\", direction = [0.0, 0.0, 1.0], pieces = [\n"
                   f"  {{ t0 = {T_START!r}, t1 = inf, coefficients = [{V_GATE!r}] }},\n] }}") if kind == "collapse" else ""
    if kind == "settle":
        column = f"""kind = "random"
name = "column"
material = "glass"
diameter = {D_P!r}
region = {{ lo = [0.0, 0.0, {Z_EDGE!r}], hi = [{X0!r}, {WIDTH!r}, {TOP!r}] }}
count = {N_COLUMN}"""
        end = T_SETTLE
    else:
        column = f"""kind = "file"
name = "column"
material = "glass"
file = "{column_csv}"
radius = {R_P!r}"""
        end = T_END
    return f"""# LIGGGHTS cross-check collapse ({kind}), written by tests/reference/liggghts_collapse/generate.py.
[simulation]
name = "liggghts_collapse_{kind}_{seed}"
seed = {seed}
end_time = {end!r}
progress = false

[domain]
lo = [0.0, 0.0, 0.0]
hi = [{LENGTH!r}, {WIDTH!r}, {TOP!r}]
cells = [20, 2, 10]
periodic = [false, true, false]

[dem]
dt = {DT!r}
skin = {SKIN!r}
rolling_friction = "epsd2"
history_lifetime = "until_rebuild"
coulomb_cap = "spring"
frozen_mass = "real"

[[materials]]
name = "glass"
density = {RHO!r}
youngs_modulus = {E_Y!r}
poisson_ratio = {NU!r}

[[materials]]
name = "glass_layer"
density = {RHO!r}
youngs_modulus = {E_Y!r}
poisson_ratio = {NU!r}

[[materials]]
name = "plexiglas"
density = 1190.0
youngs_modulus = {E_Y!r}
poisson_ratio = {NU!r}

[[material_pairs]]
a = "glass"
b = "glass"
restitution = {e_rest!r}
friction = {MU_PP!r}
rolling_friction = {MU_R!r}

[[material_pairs]]
a = "glass"
b = "glass_layer"
restitution = {e_rest!r}
friction = {MU_PP!r}
rolling_friction = {MU_R!r}

[[material_pairs]]
a = "glass_layer"
b = "glass_layer"
restitution = {e_rest!r}
friction = {MU_PP!r}
rolling_friction = {MU_R!r}

[[material_pairs]]
a = "glass"
b = "plexiglas"
restitution = {e_rest!r}
friction = {mu_pw!r}
rolling_friction = {MU_R!r}

[[material_pairs]]
a = "glass_layer"
b = "plexiglas"
restitution = {e_rest!r}
friction = {mu_pw!r}
rolling_friction = {MU_R!r}

[[walls]]
kind = "plane"
name = "floor"
material = "plexiglas"
point = [0.0, 0.0, 0.0]
normal = [0.0, 0.0, 1.0]

[[walls]]
kind = "plane"
name = "left"
material = "plexiglas"
point = [0.0, 0.0, 0.0]
normal = [1.0, 0.0, 0.0]

[[walls]]
kind = "plane"
name = "right"
material = "plexiglas"
point = [{LENGTH!r}, 0.0, 0.0]
normal = [-1.0, 0.0, 0.0]

[[walls]]
kind = "plane"
name = "top"
material = "plexiglas"
point = [0.0, 0.0, {TOP!r}]
normal = [0.0, 0.0, -1.0]

[[walls]]
# Two-sided like a LIGGGHTS mesh wall; three slice widths wide so that a particle that has crossed y = 0 or
# y = W before its periodic wrap still meets the face (LIGGGHTS: the periodic ghost copy of the mesh).
kind = "rectangle"
name = "gate"
material = "plexiglas"
origin = [{X0!r}, {-WIDTH!r}, {Z_EDGE!r}]
edge_a = [0.0, 0.0, {TOP - Z_EDGE!r}]
edge_b = [0.0, {3 * WIDTH!r}, 0.0]
two_sided = true
{gate_motion}

[[insert]]
kind = "file"
name = "fixed_layer"
material = "glass_layer"
file = "{layer_csv}"
radius = {R_P!r}
frozen = true

[[insert]]
{column}

[output]
every = {end!r}
"""


# --- packings -----------------------------------------------------------------------------------------------

def packing_paths(seed: int) -> tuple[Path, Path]:
    d = DATA / "packings"
    return d / f"seed{seed}_layer.csv", d / f"seed{seed}_column.csv"


def write_xyz_csv(path: Path, x: np.ndarray, comment: str) -> None:
    path.parent.mkdir(parents=True, exist_ok=True)
    lines = [f"# {c}" for c in comment.splitlines()] + ["x,y,z"]
    lines += [f"{p[0]:.9g},{p[1]:.9g},{p[2]:.9g}" for p in x]
    path.write_text("\n".join(lines) + "\n")


def read_xyz_csv(path: Path) -> np.ndarray:
    rows = [ln for ln in Path(path).read_text().splitlines() if ln and not ln.startswith("#")][1:]
    return np.array([[float(v) for v in ln.split(",")[:3]] for ln in rows]).reshape(-1, 3)


def build_packing(seed: int, work: Path) -> dict:
    """Insert + settle one packing in grainflow; write its layer and column CSVs (y wrapped into [0, W))."""
    import grainflow
    from grainflow.case import load_case

    wd = work / f"settle_{seed}"
    wd.mkdir(parents=True, exist_ok=True)
    layer = fixed_layer_positions(LENGTH, WIDTH, D_P, seed=seed)
    write_xyz_csv(wd / "layer.csv", layer, f"fixed layer, fixed_layer_positions({LENGTH}, {WIDTH}, {D_P}, seed={seed})")
    (wd / "case.toml").write_text(case_toml(kind="settle", seed=seed, layer_csv="layer.csv"))
    sim = grainflow.Simulation(load_case(wd / "case.toml"), out=wd / "out")
    sim.engine.setup()
    t0 = time.perf_counter()
    sim.advance(until=T_SETTLE)
    d = sim.diagnostics()
    p = sim.particles.sorted_by_id()
    x = p["x"].copy()
    x[:, 1] = np.mod(x[:, 1], WIDTH)
    mob = p["type"] == 0
    lay_path, col_path = packing_paths(seed)
    note = (f"grainflow packing, seed {seed}: {int(mob.sum())} spheres of d = {D_P} m inserted at random "
            f"(seed {seed}) and settled {T_SETTLE} s behind the closed gate at x = {X0} m;\n"
            f"E_kin = {d['ke_translational']:.3e} J at the end. Written by tests/reference/liggghts_collapse/"
            "generate.py packings.")
    write_xyz_csv(lay_path, x[~mob], f"fixed layer of the packing seed {seed} (frozen), "
                  f"fixed_layer_positions({LENGTH}, {WIDTH}, {D_P}, seed={seed})")
    write_xyz_csv(col_path, x[mob], note)
    info = {"seed": seed, "n_column": int(mob.sum()), "n_layer": int((~mob).sum()),
            "ke_end": d["ke_translational"], "wall_s": time.perf_counter() - t0,
            "column_top": float(x[mob, 2].max() + R_P)}
    print(f"packing {seed}: {info}", flush=True)
    return info


# --- LIGGGHTS -----------------------------------------------------------------------------------------------

def write_gate_stl(path: Path) -> None:
    """The gate as two triangles spanning the periodic slice exactly (y in [0, W]); LIGGGHTS wraps its ghosts."""
    a = (X0, 0.0, Z_EDGE)
    b = (X0, WIDTH, Z_EDGE)
    c = (X0, WIDTH, TOP)
    d = (X0, 0.0, TOP)
    path.write_text("solid gate\n" + _facet(a, d, c) + _facet(a, c, b) + "endsolid gate\n")


def write_trigger_stl(path: Path) -> None:
    """One small triangle above the top wall (no particle reaches it), lifted at V_TRIGGER.

    LIGGGHTS decides a mesh-motion rebuild with the mesh displacement of the previous step, one step after the
    displacement passed skin/2; grainflow decides with the current one (README G2). This mesh, 0.25 % faster
    than the gate, passes skin/2 one step earlier and so requests the rebuild at grainflow's step, for every
    interval of 469 steps (468 x 0.802e-6 > 3.75e-4 >= 467 x 0.802e-6 against 469 x 0.8e-6 > 3.75e-4 >= 468 x 0.8e-6).
    """
    z = TOP + 0.005
    path.write_text("solid trigger\n" + _facet((0.06, 0.005, z), (0.07, 0.005, z), (0.065, 0.015, z + 0.005))
                    + "endsolid trigger\n")


def _facet(p, q, r) -> str:
    return ("facet normal -1 0 0\n outer loop\n" + "".join(f"  vertex {v[0]!r} {v[1]!r} {v[2]!r}\n"
                                                            for v in (p, q, r)) + " endloop\nendfacet\n")


def write_data_file(path: Path, layer: np.ndarray, column: np.ndarray, v: np.ndarray | None = None,
                    omega: np.ndarray | None = None) -> None:
    """LIGGGHTS data file: ids 1..n in grainflow's insertion order (layer first); type 1 glass, 2 layer;
    ``v`` [m/s] and ``omega`` [1/s] of the column particles (default at rest)."""
    rows = [(2, p) for p in layer] + [(1, p) for p in column]
    with open(path, "w") as f:
        f.write("LIGGGHTS data file, tests/reference/liggghts_collapse/generate.py\n\n")
        f.write(f"{len(rows)} atoms\n3 atom types\n\n")
        f.write(f"0.0 {LENGTH!r} xlo xhi\n0.0 {WIDTH!r} ylo yhi\n0.0 {BOX_TOP!r} zlo zhi\n\nAtoms\n\n")
        for i, (t, p) in enumerate(rows, 1):
            f.write(f"{i} {t} {D_P!r} {RHO!r} {float(p[0])!r} {float(p[1])!r} {float(p[2])!r}\n")
        if v is not None:
            f.write("\nVelocities\n\n")
            z = np.zeros(3)
            for i in range(len(rows)):
                k = i - len(layer)
                a, b = (v[k], omega[k]) if k >= 0 else (z, z)
                f.write(f"{i + 1} " + " ".join(repr(float(c)) for c in (*a, *b)) + "\n")


def _nice() -> list[str]:
    """``nice -n 10`` unless this process already runs at niceness >= 10 (nice adds up, to 19)."""
    return [] if os.nice(0) >= 10 else ["nice", "-n", "10"]


def run_liggghts(seed: int, work: Path, *, tag: str = "", column_csv: Path | None = None,
                 v0: np.ndarray | None = None, omega0: np.ndarray | None = None) -> None:
    """Collapse one committed packing in LIGGGHTS (work folder <work>/liggghts_<seed><tag>); ``column_csv``,
    ``v0``, ``omega0``: other mobile particles and their initial velocities (the rolling check)."""
    wd = work / f"liggghts_{seed}{tag}"
    wd.mkdir(parents=True, exist_ok=True)
    lay_path, col_path = packing_paths(seed)
    write_data_file(wd / "packing.data", read_xyz_csv(lay_path), read_xyz_csv(column_csv or col_path), v0, omega0)
    write_gate_stl(wd / "gate.stl")
    write_trigger_stl(wd / "trigger.stl")
    (wd / "in.collapse").write_text((HERE / "in.collapse.template").read_text())
    steps = output_steps()
    early = int(round(EARLY_END / DT))
    fine = int(round(EARLY_EVERY / DT))
    coarse = int(round(LATE_EVERY / DT))
    var = {"datafile": "packing.data", "steps": str(steps[-1]), "E": repr(E_Y), "nu": repr(NU),
           "e": repr(E_REST), "mupp": repr(MU_PP), "mupw": repr(MU_PW), "mur": repr(MU_R), "L": repr(LENGTH),
           "top": repr(TOP), "vgate": repr(V_GATE), "vtrigger": repr(V_TRIGGER), "dt": repr(DT), "skin": repr(SKIN), "early": str(early),
           "fine": str(fine), "coarse": str(coarse), "keevery": str(KE_EVERY)}
    assert TOP + 0.015 + V_TRIGGER * steps[-1] * DT < BOX_TOP, "the lifted meshes would leave the LIGGGHTS box"
    cmd = _nice() + ["liggghts", "-in", "in.collapse", "-log", "log.liggghts"]
    for k, v in var.items():
        cmd += ["-var", k, v]
    t0 = time.perf_counter()
    with open(wd / "stdout.txt", "w") as out:
        rc = subprocess.run(cmd, cwd=wd, stdout=out, stderr=subprocess.STDOUT).returncode
    if rc != 0:
        raise SystemExit(f"LIGGGHTS failed for seed {seed} (rc {rc}); see {wd / 'stdout.txt'}")
    print(f"liggghts {seed}: {time.perf_counter() - t0:.0f} s", flush=True)


def read_liggghts(wd: Path, dump: str = "dump.collapse", log: str = "log.liggghts") -> dict:
    """Frames of dump.collapse as arrays sorted by id, and the thermo KE series of log.liggghts."""
    frames = {}
    with open(wd / dump) as f:
        lines = f.read().split("ITEM: TIMESTEP\n")[1:]
    for blk in lines:
        ls = blk.splitlines()
        step = int(ls[0])
        n = int(ls[2])
        a = np.array([ln.split() for ln in ls[8:8 + n]], dtype=float)
        a = a[np.argsort(a[:, 0])]
        frames[step] = {"id": a[:, 0].astype(np.int64), "type": a[:, 1].astype(int) - 1, "x": a[:, 2:5],
                        "v": a[:, 5:8], "omega": a[:, 8:11]}
    if 0 not in frames and dump == "dump.collapse":  # the dump starts one interval in; step 0: the data file, at rest
        ref = frames[min(frames)]
        atoms = (wd / "packing.data").read_text().split("Atoms\n\n")[1].split("\nVelocities")[0]
        data = [ln.split() for ln in atoms.splitlines() if ln]
        a = np.array(data, dtype=float)
        a = a[np.argsort(a[:, 0])]
        assert np.array_equal(a[:, 0].astype(np.int64), ref["id"])
        z = np.zeros((len(a), 3))
        frames[0] = {"id": ref["id"], "type": a[:, 1].astype(int) - 1, "x": a[:, 4:7], "v": z, "omega": z}
    ke = []
    for ln in (wd / log).read_text().splitlines():
        s = ln.split()
        if len(s) == 5 and s[0].isdigit():
            try:
                ke.append((int(s[0]), float(s[2]), float(s[3])))
            except ValueError:
                pass
    return {"frames": frames, "ke": np.array(ke)}


# --- grainflow ----------------------------------------------------------------------------------------------

def run_grainflow(seed: int, work: Path, *, t_end: float | None = None, steps_out: list[int] | None = None,
                  tag: str = "", perturb: float = 0.0, checkpoint: bool = False, column_csv: Path | None = None,
                  v0: np.ndarray | None = None, omega0: np.ndarray | None = None, **model) -> dict:
    """Collapse one committed packing in grainflow; frames (sorted by id) at the output steps and KE series.

    ``perturb`` [m] displaces every mobile particle by a seeded normal deviate of that size before the set-up
    (the twin run that measures grainflow's own sensitivity); ``model`` overrides case_toml's mu_pw / e_rest;
    ``checkpoint`` writes the final state (with contact histories) to <work>/grainflow_<seed><tag>/end;
    ``column_csv``, ``v0``, ``omega0``: other mobile particles and their initial velocities (rolling check).
    """
    import grainflow
    from grainflow.case import load_case

    wd = work / f"grainflow_{seed}{tag}"
    wd.mkdir(parents=True, exist_ok=True)
    lay_path, col_path = packing_paths(seed)
    (wd / "case.toml").write_text(case_toml(kind="collapse", seed=seed, layer_csv=str(lay_path),
                                            column_csv=str(column_csv or col_path), **model))
    sim = grainflow.Simulation(load_case(wd / "case.toml"), out=wd / "out")
    if v0 is not None:
        mob = np.nonzero(np.asarray(sim.particles.type) == 0)[0]
        mob = mob[np.argsort(np.asarray(sim.particles.id)[mob])]  # id order = the column file's order
        sim.particles.v[mob] = v0
        sim.particles.omega[mob] = omega0
    if perturb:
        x = np.asarray(sim.particles.x)
        mob = np.asarray(sim.particles.type) == 0
        x[mob] += perturb * np.random.default_rng(seed).standard_normal((int(mob.sum()), 3))
    sim.engine.setup()
    n_end = int(round((T_END if t_end is None else t_end) / DT))
    out_steps = [s for s in (steps_out if steps_out is not None else output_steps()) if s <= n_end]
    events = sorted(set(out_steps) | set(range(0, n_end + 1, KE_EVERY)))
    frames, ke = {}, []
    t0 = time.perf_counter()
    for s in events:
        sim.advance(steps=s - sim.step)
        if s % KE_EVERY == 0:
            et, er = sim.engine.kinetic_energy()
            ke.append((s, et, er))
        if s in out_steps:
            p = sim.particles.sorted_by_id()
            frames[s] = {"id": p["id"], "type": p["type"], "x": p["x"], "v": p["v"], "omega": p["omega"]}
    print(f"grainflow {seed}: {time.perf_counter() - t0:.0f} s for {n_end} steps", flush=True)
    if checkpoint:
        sim.write_checkpoint(wd / "end")
    return {"frames": frames, "ke": np.array(ke)}


def save_run(path: Path, run: dict) -> None:
    steps = sorted(run["frames"])
    np.savez(path, steps=np.array(steps), ke=run["ke"],
             **{f"{k}_{s}": run["frames"][s][k] for s in steps for k in ("id", "type", "x", "v", "omega")})


def load_run(path: Path) -> dict:
    z = np.load(path)
    frames = {int(s): {k: z[f"{k}_{s}"] for k in ("id", "type", "x", "v", "omega")} for s in z["steps"]}
    return {"frames": frames, "ke": z["ke"]}


# --- rolling check: isolated spheres rolling on the frozen layer, the same start in both codes --------------

ROLL_V0 = 0.5               # initial speed of the rolling spheres [m/s] (the fastest spheres of the late sheet)
ROLL_X = (0.10, 0.13, 0.16, 0.19)          # their start x [m] (on the bare layer, ahead of any deposit)
ROLL_Y = (1.5 * D_P, 4.5 * D_P, 7.5 * D_P)  # their start y [m] (three lanes across the slice)


def rolling_start(layer: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Spheres placed 0.1 mm above the frozen layer (clear of every layer sphere and the floor), moving in +x
    at ROLL_V0 and spinning at ROLL_V0 / r about +y (rolling without slip on a flat bed)."""
    x = []
    for x0 in ROLL_X:
        for y0 in ROLL_Y:
            dy = np.abs(layer[:, 1] - y0)
            dy = np.minimum(dy, WIDTH - dy)
            rho2 = (layer[:, 0] - x0) ** 2 + dy**2
            near = rho2 < D_P**2
            z = max(R_P, float(np.max(layer[near, 2] + np.sqrt(D_P**2 - rho2[near])))) if near.any() else R_P
            x.append((x0, y0, z + 1e-4))
    x = np.array(x)
    v = np.tile([ROLL_V0, 0.0, 0.0], (len(x), 1))
    w = np.tile([0.0, ROLL_V0 / R_P, 0.0], (len(x), 1))
    return x, v, w


BOUNCE_V0 = (0.45, 0.0, 0.3)  # launch velocity of the bouncing spheres [m/s] (the airborne spheres ahead of the
BOUNCE_DZ = 3e-3              # tip at 0.3 s: 0.4-0.5 m/s); launch height above the layer contact [m]


def bouncing_start(layer: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """The rolling check's spheres lifted BOUNCE_DZ higher, launched at BOUNCE_V0 without spin: they hop along
    the frozen layer (the airborne part of the sheet ahead of the tip), hitting layer spheres and the floor."""
    x, _, _ = rolling_start(layer)
    x[:, 2] += BOUNCE_DZ
    return x, np.tile(BOUNCE_V0, (len(x), 1)), np.zeros((len(x), 3))


def rolling_check(work: Path, seed: int = 1, kind: str = "rolling") -> dict:
    """The late front's spheres in isolation: ROLL_X x ROLL_Y spheres start rolling (``kind`` "rolling") or
    hopping ("bouncing", bouncing_start) on packing ``seed``'s frozen layer (its gate lifting as in the collapse,
    far behind them) in both codes from the same numbers, to T_END.
    Returns per output time the largest distance between the same sphere in the two codes, and per code the
    mean speed and mean x of the spheres (the deceleration by rolling friction and the layer's bumps)."""
    lay_path, _ = packing_paths(seed)
    x, v, w = (rolling_start if kind == "rolling" else bouncing_start)(read_xyz_csv(lay_path))
    col = work / f"{kind}_column.csv"
    write_xyz_csv(col, x, f"{kind} check: spheres on the frozen layer (generate.py {kind}_start)")
    run_liggghts(seed, work, tag=f"_{kind}", column_csv=col, v0=v, omega0=w)
    lg = read_liggghts(work / f"liggghts_{seed}_{kind}")
    gf = run_grainflow(seed, work, tag=f"_{kind}", column_csv=col, v0=v, omega0=w)
    mob0 = lg["frames"][0]["type"] == 0  # LIGGGHTS' frame 0 is rebuilt from the data file's positions: its velocities
    lg["frames"][0]["v"] = lg["frames"][0]["v"].copy()
    lg["frames"][0]["omega"] = lg["frames"][0]["omega"].copy()
    lg["frames"][0]["v"][mob0], lg["frames"][0]["omega"][mob0] = v, w
    out = {"n": len(x), "v0": ROLL_V0 if kind == "rolling" else list(BOUNCE_V0), "divergence": divergence(gf, lg)}
    m = RHO * math.pi / 6 * D_P**3
    for code, run in (("grainflow", gf), ("liggghts", lg)):
        steps = sorted(run["frames"])
        sp, xm, ek = [], [], []
        for s in steps:
            fr = run["frames"][s]
            mob = np.asarray(fr["type"]) == 0
            sp.append(float(np.mean(np.linalg.norm(fr["v"][mob], axis=1))))
            xm.append(float(np.mean(fr["x"][mob, 0])))
            ek.append(float(0.5 * m * np.sum(fr["v"][mob] ** 2) + 0.2 * m * R_P**2 * np.sum(fr["omega"][mob] ** 2)))
        out[code] = {"t": [s * DT for s in steps], "mean_speed": sp, "mean_x": xm, "ke": ek,
                     "x_end": run["frames"][steps[-1]]["x"][np.asarray(run["frames"][steps[-1]]["type"]) == 0,
                                                            0].tolist()}
    (work / f"{kind}.json").write_text(json.dumps(out))
    return out


# --- continuation of runs that have not come to rest ---------------------------------------------------------

def extend_run(seed: int, work: Path, code: str) -> None:
    """Continue <work>/<code>_<seed> from its final state to T_END: frames every LATE_EVERY, KE every KE_EVERY
    steps, appended to <code>_<seed>.npz (the previous file is kept as <code>_<seed>_to<step>.npz).

    grainflow continues from its checkpoint bit for bit (as the straight run would). LIGGGHTS reads its
    restart.end (in.extend.template): granular pair styles do not restart exactly (the first force evaluation
    uses full-step velocities) and the gate and trigger meshes, above the closed top since t = 0.15 s, are left
    out, so its mesh-motion rebuilds stop; both are round-off-sized changes to runs that are independent
    realisations of the collapse long before (docs/collapse-liggghts.md).
    """
    path = work / f"{code}_{seed}.npz"
    old = load_run(path)
    n_from, n_end = max(old["frames"]), int(round(T_END / DT))
    if n_end <= n_from:
        raise SystemExit(f"{path} already reaches step {n_from} >= {n_end}")
    coarse = int(round(LATE_EVERY / DT))
    steps_out = [s for s in range(n_from + coarse, n_end + 1, coarse)]
    t0 = time.perf_counter()
    if code == "grainflow":
        import grainflow
        from grainflow.case import load_case

        wd = work / f"grainflow_{seed}"
        sim = grainflow.Simulation(load_case(wd / "case.toml"), out=wd / "out")
        sim.read_checkpoint(wd / "end")
        assert sim.step == n_from, (sim.step, n_from)
        p = sim.particles.sorted_by_id()
        assert np.array_equal(p["x"], old["frames"][n_from]["x"]), "checkpoint is not the last frame of the run"
        frames, ke = {}, []
        for s in sorted(set(steps_out) | set(range(n_from + KE_EVERY, n_end + 1, KE_EVERY))):
            sim.advance(steps=s - sim.step)
            if s % KE_EVERY == 0:
                ke.append((s, *sim.engine.kinetic_energy()))
            if s in steps_out:
                p = sim.particles.sorted_by_id()
                frames[s] = {"id": p["id"], "type": p["type"], "x": p["x"], "v": p["v"], "omega": p["omega"]}
        sim.write_checkpoint(wd / "end")
        new = {"frames": frames, "ke": np.array(ke)}
    else:
        wd = work / f"liggghts_{seed}"
        (wd / "in.extend").write_text((HERE / "in.extend.template").read_text())
        dump, log = f"dump.extend_{n_from}", f"log.extend_{n_from}"
        var = {"steps": str(n_end - n_from), "E": repr(E_Y), "nu": repr(NU), "e": repr(E_REST), "mupp": repr(MU_PP),
               "mupw": repr(MU_PW), "mur": repr(MU_R), "L": repr(LENGTH), "top": repr(TOP), "dt": repr(DT),
               "skin": repr(SKIN), "coarse": str(coarse), "keevery": str(KE_EVERY), "dumpfile": dump}
        cmd = _nice() + ["liggghts", "-in", "in.extend", "-log", log]
        for k, v in var.items():
            cmd += ["-var", k, v]
        with open(wd / f"stdout.extend_{n_from}.txt", "w") as out:
            rc = subprocess.run(cmd, cwd=wd, stdout=out, stderr=subprocess.STDOUT).returncode
        if rc != 0:
            raise SystemExit(f"LIGGGHTS extension failed for seed {seed} (rc {rc}); see {wd}")
        new = read_liggghts(wd, dump, log)
        # The dump's first frame is the restart state itself: the run's last frame (y possibly wrapped by W).
        d = new["frames"][n_from]["x"] - old["frames"][n_from]["x"]
        d[:, 1] -= WIDTH * np.round(d[:, 1] / WIDTH)
        assert np.abs(d).max() < 1e-12, f"restart differs from the last frame by {np.abs(d).max():.3e} m"
        del new["frames"][n_from]
        new["ke"] = new["ke"][new["ke"][:, 0] > n_from]
    path.rename(work / f"{code}_{seed}_to{n_from}.npz")
    save_run(path, {"frames": {**old["frames"], **new["frames"]}, "ke": np.concatenate([old["ke"], new["ke"]])})
    print(f"{code} {seed}: extended {n_from} -> {n_end} steps in {time.perf_counter() - t0:.0f} s", flush=True)


# --- reduction (the same functions for both codes) ----------------------------------------------------------

def frame_summary(fr: dict) -> dict:
    """Final-deposit numbers of one frame: docs/collapse.md §6 procedures of grainflow.analysis.collapse."""
    x, typ = np.asarray(fr["x"], float).copy(), np.asarray(fr["type"])
    x[:, 1] = np.mod(x[:, 1], WIDTH)
    r = np.full(len(x), R_P)
    lay = typ == 1
    z_L = C.fixed_layer_top(x[lay, 2], r[lay])
    prof = C.surface_profile(x, r, d_p=D_P, length=LENGTH, width=WIDTH)
    tf = C.top_foot_angles(prof["x"], prof["h"], d_p=D_P, x_gate=X0, z_L=z_L)
    fa = C.fast_slope_angle(prof["x"], prof["h"], d_p=D_P, z_L=z_L)
    h = C.final_height(prof["x"], prof["h"], d_p=D_P)
    return {"z_L": z_L, "top": tf["top"]["angle"], "foot": tf["foot"]["angle"], "slope": fa["angle"],
            "height": h, "height_above_layer": h - z_L, "x_toe": tf["x_toe"], "profile_h": prof["h"].tolist()}


def tip_series(run: dict) -> tuple[np.ndarray, np.ndarray]:
    steps = sorted(run["frames"])
    t, tips = [], []
    for s in steps:
        fr = run["frames"][s]
        mob = np.asarray(fr["type"]) == 0
        lay = ~mob
        z_L = C.fixed_layer_top(fr["x"][lay, 2], np.full(int(lay.sum()), R_P))
        t.append(s * DT)
        tips.append(C.tip_position(fr["x"][mob], np.full(int(mob.sum()), R_P), z_L=z_L, d_p=D_P))
    t, tips = np.array(t), np.array(tips)
    ok, _ = C.reject_tip_outliers(t, tips, d_p=D_P)
    return t, np.where(ok, tips, np.nan)


def ke_frames(run: dict) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Translational and rotational KE of the mobile particles per output frame (C.kinetic_energy)."""
    steps = sorted(run["frames"])
    m = RHO * math.pi / 6 * D_P**3
    et, er = [], []
    for s in steps:
        fr = run["frames"][s]
        mob = np.asarray(fr["type"]) == 0
        a, b = C.kinetic_energy(np.full(len(mob), m), np.full(len(mob), R_P), fr["v"], fr["omega"], mob)
        et.append(a)
        er.append(b)
    return np.array(steps) * DT, np.array(et), np.array(er)


def divergence(a: dict, b: dict) -> dict:
    """Per output time: max and rms distance between the same particle in two runs (mobile only)."""
    steps = sorted(set(a["frames"]) & set(b["frames"]))
    out = {"t": [], "max": [], "rms": []}
    for s in steps:
        fa, fb = a["frames"][s], b["frames"][s]
        assert np.array_equal(fa["id"], fb["id"])
        mob = np.asarray(fa["type"]) == 0
        d = fa["x"][mob] - fb["x"][mob]
        d[:, 1] -= WIDTH * np.round(d[:, 1] / WIDTH)
        dist = np.sqrt(np.einsum("ij,ij->i", d, d))
        out["t"].append(s * DT)
        out["max"].append(float(dist.max()))
        out["rms"].append(float(np.sqrt(np.mean(dist**2))))
    return out


SHEET_T0 = 0.3              # the sparse front sheet is measured from this time on [s]


def sheet_deceleration(run: dict, t0: float = SHEET_T0) -> dict:
    """Mean rate of change of the horizontal speed of isolated spheres rolling on the frozen layer [m/s^2].

    Between consecutive 5 ms frames after ``t0``: mobile spheres in the lowest band (z - r < z_L + d), faster
    than 5 cm/s in both frames, with no other mobile sphere within 1.05 d in either frame (they touch only the
    layer, the floor or a wall), more than 2 d from the side walls. dv/dt of each such sphere over the interval;
    mean, standard error and count. This is the late front's motion that decides where the tip comes to rest.
    """
    steps = [k for k in sorted(run["frames"]) if k * DT >= t0 - 1e-9]
    acc = []
    for s0, s1 in zip(steps[:-1], steps[1:]):
        sel = []
        for s in (s0, s1):
            fr = run["frames"][s]
            mob = np.asarray(fr["type"]) == 0
            lay = ~mob
            x = fr["x"][mob]
            z_L = C.fixed_layer_top(fr["x"][lay, 2], np.full(int(lay.sum()), R_P))
            n = C.neighbour_counts(x, 1.05 * D_P, period=(None, WIDTH, None))
            vh = np.hypot(fr["v"][mob, 0], fr["v"][mob, 1])
            ok = (x[:, 2] - R_P < z_L + D_P) & (n == 0) & (vh > 0.05) & (x[:, 0] > 2 * D_P) & (
                x[:, 0] < LENGTH - 2 * D_P)
            sel.append((ok, vh))
        ok = sel[0][0] & sel[1][0]
        acc.extend(((sel[1][1] - sel[0][1])[ok] / ((s1 - s0) * DT)).tolist())
    a = np.array(acc)
    return {"mean": float(a.mean()) if a.size else float("nan"),
            "sem": float(a.std(ddof=1) / math.sqrt(a.size)) if a.size > 1 else float("nan"), "n": int(a.size)}


def truncate_run(run: dict, t_end: float) -> dict:
    """The frames of ``run`` up to ``t_end`` [s] and its KE samples up to then (a shorter run, as if stopped)."""
    n = int(round(t_end / DT))
    return {"frames": {k: v for k, v in run["frames"].items() if k <= n},
            "ke": run["ke"][run["ke"][:, 0] <= n] if len(run["ke"]) else run["ke"]}


def reduce_run(run: dict) -> dict:
    """KE and tip on the 5 ms grid, the run-out (last accepted tip), slopes and final height of the last frame,
    and how far the run is from rest at its last frame.

    Rest: ``ke_end_over_peak`` is the total (translational + rotational) KE of the mobile particles at the last
    frame over its peak; the run is ``at_rest`` below REST_FRACTION. ``tip_range_late`` is max - min of the
    accepted tips over the last 100 ms [m] (the front itself has stopped when it is 0); ``n_moving`` counts the
    mobile spheres faster than 1 cm/s at the end, ``ke_end_ahead_frac`` is the part of the final KE carried by
    spheres more than one diameter ahead of the final tip (isolated spheres the tip rule ignores).
    """
    t, et, er = ke_frames(run)
    tt, tips = tip_series(run)
    good = np.nonzero(np.isfinite(tips))[0]
    last = run["frames"][max(run["frames"])]
    fin = frame_summary(last)
    grid = np.isclose(np.mod(t + 1e-9, LATE_EVERY), 0.0, atol=1e-6)
    ek = et + er
    runout = float(tips[good[-1]]) if good.size else float("nan")
    mob = np.asarray(last["type"]) == 0
    m = RHO * math.pi / 6 * D_P**3
    e_p = 0.5 * m * np.einsum("ij,ij->i", last["v"][mob], last["v"][mob]) + 0.5 * (0.4 * m * R_P**2) * np.einsum(
        "ij,ij->i", last["omega"][mob], last["omega"][mob])
    ahead = last["x"][mob, 0] > runout + D_P
    late = good[tt[good] >= tt[-1] - 0.1 - 1e-9]
    return {"t_end": float(tt[-1]), "ke_translational": et[grid].tolist(), "ke_rotational": er[grid].tolist(),
            "tip": [None if not np.isfinite(v) else float(v) for v in tips[grid]],
            "runout": runout,
            # While single rolling particles still join and leave the front cluster they move the last tip by
            # up to 3 d from frame to frame; the median over the last RUNOUT_WINDOW is the steadier run-out.
            "runout_late": float(np.nanmedian(tips[tt >= tt[-1] - RUNOUT_WINDOW - 1e-9])),
            "ke_peak": float(ek.max()), "t_ke_peak": float(t[int(np.argmax(ek))]),
            "ke_end_over_peak": float(ek[-1] / ek.max()), "at_rest": bool(ek[-1] < REST_FRACTION * ek.max()),
            "ke_t_end_over_peak": float(et[-1] / et.max()),
            "tip_range_late": float(np.ptp(tips[late])) if late.size else float("nan"),
            "n_moving": int((np.linalg.norm(last["v"][mob], axis=1) > 0.01).sum()),
            "ke_end_ahead_frac": float(e_p[ahead].sum() / max(e_p.sum(), 1e-300)),
            "sheet_decel": sheet_deceleration(run),
            **{k: fin[k] for k in ("top", "foot", "slope", "height", "height_above_layer", "z_L", "x_toe")}}


def ke_split(path: Path, t0: float = 0.300, t1: float = 0.335) -> dict:
    """Where the translational KE of one run sits, mean over its output frames in [t0, t1] [J]: mobile spheres
    behind the tip (x <= tip, "bulk") and ahead of it ("sheet"), the sheet's airborne part (centre more than
    0.3 d above the layer top) and vertical part (v_z), the rotational KE of all mobile spheres, and the number
    of sheet spheres (docs/collapse-liggghts.md, "Where the KE difference at 0.3 s sits")."""
    z = np.load(path)
    m = RHO * math.pi / 6 * D_P**3
    acc = []
    for s in (int(k) for k in z["steps"]):
        if not (t0 - 1e-9 <= s * DT <= t1 + 1e-9):
            continue
        x, v, w, typ = z[f"x_{s}"], z[f"v_{s}"], z[f"omega_{s}"], z[f"type_{s}"]
        mob = typ == 0
        z_L = C.fixed_layer_top(x[~mob, 2], np.full(int((~mob).sum()), R_P))
        xm = x[mob].copy()
        xm[:, 1] = np.mod(xm[:, 1], WIDTH)
        tip = C.tip_position(xm, np.full(len(xm), R_P), z_L=z_L, d_p=D_P)
        et = 0.5 * m * np.einsum("ij,ij->i", v[mob], v[mob])
        ahead = xm[:, 0] > tip
        air = ahead & (xm[:, 2] - R_P > z_L + 0.3 * D_P)
        acc.append((et[~ahead].sum(), et[ahead].sum(), et[air].sum(), 0.5 * m * np.sum(v[mob][ahead, 2] ** 2),
                    0.2 * m * R_P**2 * np.sum(w[mob] ** 2), float(ahead.sum())))
    a = np.mean(np.array(acc), axis=0)
    return dict(zip(("bulk", "sheet", "sheet_airborne", "sheet_vertical", "rotational", "n_sheet"), a.tolist()))


def ke_split_table(work: Path, seeds, t0: float = 0.300, t1: float = 0.335) -> str:
    """ke_split of both codes' runs per seed as a markdown table, with mean +- sd, Welch t and paired t."""
    keys = ("bulk", "sheet", "sheet_airborne", "sheet_vertical", "rotational", "n_sheet")
    r = {(c, s): ke_split(work / f"{c}_{s}.npz", t0, t1) for s in seeds for c in ("grainflow", "liggghts")}
    sc = {k: (1.0 if k == "n_sheet" else 1e6) for k in keys}
    lines = ["| seed | KE_t bulk (x ≤ tip) [µJ] | KE_t sheet (x > tip) [µJ] | of it airborne [µJ] | sheet, vertical "
             "part [µJ] | KE_r all [µJ] | spheres in the sheet |", "|---|" + "---|" * len(keys)]
    for s in seeds:
        lines.append(f"| {s} | " + " | ".join(f"{r[('grainflow', s)][k] * sc[k]:.0f} / {r[('liggghts', s)][k] * sc[k]:.0f}"
                                             for k in keys) + " |")
    g = {k: np.array([r[("grainflow", s)][k] for s in seeds]) for k in keys}
    lg = {k: np.array([r[("liggghts", s)][k] for s in seeds]) for k in keys}
    n = len(seeds)
    lines.append("| mean ± sd | " + " | ".join(
        f"{g[k].mean() * sc[k]:.0f} ± {g[k].std(ddof=1) * sc[k]:.0f} / {lg[k].mean() * sc[k]:.0f} ± "
        f"{lg[k].std(ddof=1) * sc[k]:.0f}" for k in keys) + " |")
    lines.append("| Welch t (paired t) | " + " | ".join(
        f"{(g[k].mean() - lg[k].mean()) / math.sqrt(g[k].var(ddof=1) / n + lg[k].var(ddof=1) / n):+.1f} "
        f"({(g[k] - lg[k]).mean() / ((g[k] - lg[k]).std(ddof=1) / math.sqrt(n)):+.1f})" for k in keys) + " |")
    lines.append(f"| grainflow < LIGGGHTS in | " + " | ".join(f"{int(np.sum(g[k] < lg[k]))} of {n}" for k in keys) + " |")
    return "\n".join(lines)


def _round(o, digits: int = 6):
    """Floats to ``digits`` significant digits (the reference file stays small); NaN to None."""
    if isinstance(o, float):
        return None if not math.isfinite(o) else float(f"{o:.{digits}g}")
    if isinstance(o, dict):
        return {k: _round(v, digits) for k, v in o.items()}
    if isinstance(o, (list, tuple)):
        return [_round(v, digits) for v in o]
    return o


def stats(values: list[float]) -> dict:
    v = np.asarray(values, float)
    return {"mean": float(v.mean()), "std": float(v.std(ddof=1)) if v.size > 1 else float("nan"), "n": int(v.size)}


#: Earlier ends of the same runs that reduce_all also reports (0.5 s: the end of the first study) [s].
SNAPSHOT_TS = (0.5, 1.0)
SNAPSHOT_KEYS = ("runout", "runout_late", "top", "foot", "slope", "height_above_layer", "x_toe")


def engine_digest() -> str:
    """sha256 of the grainflow engine module in use (which build made the grainflow runs)."""
    import hashlib

    import grainflow
    so = sorted(Path(grainflow.__file__).parent.glob("_engine*.so"))
    return hashlib.sha256(so[0].read_bytes()).hexdigest() if so else "unknown"


def reduce_all(work: Path, seeds, data: Path = DATA) -> None:
    ref = {"setup": {"d_p": D_P, "rho": RHO, "E": E_Y, "nu": NU, "e": E_REST, "mu_pp": MU_PP, "mu_pw": MU_PW,
                     "mu_r": MU_R, "length": LENGTH, "width": WIDTH, "top": TOP, "x0": X0, "z_edge": Z_EDGE,
                     "v_gate": V_GATE, "dt": DT, "skin": SKIN, "t_settle": T_SETTLE, "t_end": T_END,
                     "n_column": N_COLUMN, "liggghts": "3.8.0+repack1-9+b2 (Debian)",
                     "rest_fraction": REST_FRACTION, "grainflow_engine_sha256": engine_digest()},
           "grid_t": [s * DT for s in output_steps() if s % int(round(LATE_EVERY / DT)) == 0],
           "divergence_t": [s * DT for s in output_steps()], "seeds": {}}
    for seed in seeds:
        # One seed's reduction is cached in the work folder (reduced_<seed>_t<t_end>.json, unrounded) and reused
        # while it is newer than both runs' npz files and early_seed1.npz exists: seeds added later are then
        # reduced alone, and the others' numbers are the same bits as before.
        cache = work / f"reduced_{seed}_t{T_END:g}.json"
        npz = [work / f"{c}_{seed}.npz" for c in ("liggghts", "grainflow")]
        if cache.exists() and all(cache.stat().st_mtime > f.stat().st_mtime for f in npz) and (
                seed != seeds[0] or (data / "early_seed1.npz").exists()):
            ref["seeds"][str(seed)] = json.loads(cache.read_text())
            print(f"seed {seed}: reduction from {cache}", flush=True)
            continue
        # Runs continued beyond T_END are reduced as if they had stopped there; a shorter one is an error.
        lg, gf = (truncate_run(load_run(work / f"{c}_{seed}.npz"), T_END) for c in ("liggghts", "grainflow"))
        for c, r in (("liggghts", lg), ("grainflow", gf)):
            if max(r["frames"]) != int(round(T_END / DT)):
                raise SystemExit(f"{c} run of seed {seed} ends at step {max(r['frames'])}, not at t_end = {T_END} s")
        dv = divergence(gf, lg)
        ref["seeds"][str(seed)] = {"liggghts": reduce_run(lg), "grainflow": reduce_run(gf),
                                   "divergence_max": dv["max"], "divergence_rms": dv["rms"]}
        for ts in (t for t in SNAPSHOT_TS if t < T_END - 1e-9):
            # The same runs stopped earlier, reduced as if they had ended there (at 0.5 s: the numbers of the
            # 0.5 s study, whose runs were these runs' first 0.5 s).
            for code, run in (("liggghts", lg), ("grainflow", gf)):
                r = reduce_run(truncate_run(run, ts))
                ref["seeds"][str(seed)][code][f"t{ts:g}"] = {k: r[k] for k in SNAPSHOT_KEYS + ("ke_end_over_peak",
                                                                                          "ke_t_end_over_peak")}
        if seed == seeds[0]:
            s_early = int(round(EARLY_TEST_T / DT))
            fr = lg["frames"][s_early]
            mob = fr["type"] == 0
            np.savez_compressed(data / "early_seed1.npz", step=s_early, id=fr["id"][mob], x=fr["x"][mob])
        cache.write_text(json.dumps(ref["seeds"][str(seed)]))
        print(f"seed {seed}: reduced", flush=True)
    for code in ("liggghts", "grainflow"):
        per = [ref["seeds"][str(s)][code] for s in seeds]
        st = {k: stats([p[k] for p in per]) for k in SNAPSHOT_KEYS + ("ke_end_over_peak", "ke_t_end_over_peak",
                                                                       "tip_range_late")}
        for ts in SNAPSHOT_TS:
            if f"t{ts:g}" in per[0]:
                st[f"t{ts:g}"] = {k: stats([p[f"t{ts:g}"][k] for p in per]) for k in SNAPSHOT_KEYS}
        ke = np.array([p["ke_translational"] for p in per])
        st["ke_mean"] = ke.mean(axis=0).tolist()
        st["ke_std"] = ke.std(axis=0, ddof=1).tolist()
        ref[f"stats_{code}"] = st
    if (work / "forces.json").exists():
        ref["forces_check"] = json.loads((work / "forces.json").read_text())
    for kind in ("rolling", "bouncing"):
        roll = work / f"{kind}.json" if (work / f"{kind}.json").exists() else work.parent / kind / f"{kind}.json"
        if roll.exists():
            r = json.loads(roll.read_text())
            ref[kind] = {"n": r["n"], "v0": r["v0"], "t": r["divergence"]["t"], "max": r["divergence"]["max"],
                         **{c: {k: r[c][k] for k in ("mean_speed", "mean_x", "x_end", "ke") if k in r[c]}
                            for c in ("grainflow", "liggghts")}}
    sens = work / f"sensitivity_{seeds[0]}.json"
    if sens.exists():
        ref["sensitivity"] = {"seed": seeds[0], **{k: {"max": v["max"], "rms": v["rms"]}
                                                   for k, v in json.loads(sens.read_text()).items()}}
    data.mkdir(parents=True, exist_ok=True)
    (data / "reference.json").write_text(json.dumps(_round(ref), separators=(",", ":")) + "\n")
    print(f"wrote {data / 'reference.json'}")


def sensitivity(work: Path, seed: int = 1) -> dict:
    """Early divergence yardsticks for one packing, over the fine-output window (EARLY_END):

    * ``twin``: grainflow against itself with every mobile particle displaced by 1e-15 m (round-off scale);
    * ``mu_pw_-1%``: grainflow with the particle-wall friction 0.5 -> 0.495;
    * ``e_0.97``: grainflow with restitution 0.98 -> 0.97;
    each against the unperturbed grainflow run, next to grainflow against LIGGGHTS.
    """
    steps = [s for s in output_steps() if s <= int(round(EARLY_END / DT))]
    base = run_grainflow(seed, work, t_end=EARLY_END, steps_out=steps)
    lig = load_run(work / f"liggghts_{seed}.npz")
    out = {"liggghts": divergence(base, lig)}
    for tag, kw in (("twin", {"perturb": 1e-15}), ("mu_pw_-1%", {"mu_pw": 0.99 * MU_PW}),
                    ("e_0.97", {"e_rest": 0.97})):
        r = run_grainflow(seed, work, t_end=EARLY_END, steps_out=steps, tag="_" + tag.replace("%", "pc"), **kw)
        out[tag] = divergence(base, r)
    (work / f"sensitivity_{seed}.json").write_text(json.dumps(out))
    return out


def check_forces(work: Path, seed: int = 1, steps: int = 460, every: int = 10) -> dict:
    """Force-by-force check of the walls: LIGGGHTS and grainflow forces and torques on every particle every
    ``every`` steps for the first ``steps`` steps (before the first mesh-triggered rebuild at step 469), with the
    gate at rest and lifted. Prints and returns the largest |dF| [N] and |dT| [N m] over all particles."""
    import grainflow
    from grainflow.case import load_case

    out = {}
    for v in (0.0, V_GATE):
        wd = work / f"forces_v{v}"
        wd.mkdir(parents=True, exist_ok=True)
        lay_path, col_path = packing_paths(seed)
        write_data_file(wd / "packing.data", read_xyz_csv(lay_path), read_xyz_csv(col_path))
        write_gate_stl(wd / "gate.stl")
        write_trigger_stl(wd / "trigger.stl")
        t = (HERE / "in.collapse.template").read_text()
        t = t[:t.index("variable nextdump")] + (
            f"dump d all custom {every} dump.forces id type fx fy fz tqx tqy tqz\n"
            'dump_modify d sort id format "%d %d %.17g %.17g %.17g %.17g %.17g %.17g"\n'
            f"run {steps}\n")
        (wd / "in.forces").write_text(t)
        var = {"datafile": "packing.data", "E": repr(E_Y), "nu": repr(NU), "e": repr(E_REST), "mupp": repr(MU_PP),
               "mupw": repr(MU_PW), "mur": repr(MU_R), "L": repr(LENGTH), "top": repr(TOP), "vgate": repr(v),
               "vtrigger": repr(V_TRIGGER if v else 0.0), "dt": repr(DT), "skin": repr(SKIN),
               "keevery": str(steps)}
        cmd = ["liggghts", "-in", "in.forces", "-log", "none"] + [a for k, x in var.items() for a in ("-var", k, x)]
        subprocess.run(cmd, cwd=wd, stdout=subprocess.DEVNULL, stderr=subprocess.STDOUT, check=True)
        frames = {}
        for blk in (wd / "dump.forces").read_text().split("ITEM: TIMESTEP\n")[1:]:
            ls = blk.splitlines()
            a = np.array([ln.split() for ln in ls[8:8 + int(ls[2])]], dtype=float)
            frames[int(ls[0])] = a[np.argsort(a[:, 0])]
        case = case_toml(kind="collapse", seed=seed, layer_csv=str(lay_path), column_csv=str(col_path))
        if v == 0.0:
            case = case.replace(f"coefficients = [{V_GATE!r}]", "coefficients = [0.0]")
        (wd / "case.toml").write_text(case)
        sim = grainflow.Simulation(load_case(wd / "case.toml"), out=wd / "out")
        sim.engine.setup()
        df = dT = 0.0
        for k in sorted(frames):
            sim.advance(steps=k - sim.step)
            p = sim.particles.sorted_by_id()
            df = max(df, float(np.abs(p["f"] - frames[k][:, 2:5]).max()))
            dT = max(dT, float(np.abs(p["torque"] - frames[k][:, 5:8]).max()))
        fmax = float(np.abs(frames[max(frames)][:, 2:5]).max())
        out[f"v_gate={v}"] = {"max_dF": df, "max_dT": dT, "max_F": fmax}
        print(f"gate {v} m/s, steps 0-{steps}: max |dF| = {df:.3e} N (largest |F| {fmax:.3e} N), "
              f"max |dT| = {dT:.3e} N m", flush=True)
    return out


def _compare_line(key: str, g: dict, lg: dict, tol: float) -> str:
    """One criterion: difference of the means, its standard error (Welch) and the verdict against ``tol``."""
    dlt = g["mean"] - lg["mean"]
    se = math.sqrt(g["std"] ** 2 / g["n"] + lg["std"] ** 2 / lg["n"])
    # Welch-Satterthwaite degrees of freedom of the difference of the two means.
    df = se**4 / ((g["std"] ** 2 / g["n"]) ** 2 / (g["n"] - 1) + (lg["std"] ** 2 / lg["n"]) ** 2 / (lg["n"] - 1))
    unit = f" = {dlt / D_P:.2f} d" if tol == D_P else ""
    return (f"{key}: grainflow {g['mean']:.5g} +- {g['std']:.2g}, LIGGGHTS {lg['mean']:.5g} +- {lg['std']:.2g} "
            f"(n = {g['n']}, {lg['n']}), diff {dlt:.3g}{unit}, s.e. {se:.2g} (diff/s.e. {dlt / se:.2f}, Welch df "
            f"{df:.1f}), tol {tol:g} -> {'PASS' if abs(dlt) <= tol else 'FAIL'}")


def student_t_sf(x: float, nu: float) -> float:
    """Upper tail P(T > x) of Student's t with ``nu`` degrees of freedom, x >= 0 (quadrature of the density;
    no SciPy here). Checked: 2 sf(1.96, 1e6) = 0.0500, 2 sf(2, 9) = 0.0766."""
    u = np.linspace(float(x), float(x) + 400.0, 800001)
    c = math.exp(math.lgamma((nu + 1) / 2) - math.lgamma(nu / 2)) / math.sqrt(nu * math.pi)
    return float(np.trapezoid(c * (1.0 + u**2 / nu) ** (-(nu + 1) / 2), u))


def _ke_compare(g: np.ndarray, lg: np.ndarray) -> dict:
    """KE criterion and Welch t on the grid for per-seed KE arrays g, lg [seeds x grid times]."""
    n, m = len(g), len(lg)
    mg, ml = g.mean(axis=0), lg.mean(axis=0)
    sg, sl = g.std(axis=0, ddof=1), lg.std(axis=0, ddof=1)
    d = mg - ml
    se = np.sqrt(sg**2 / n + sl**2 / m)
    with np.errstate(invalid="ignore", divide="ignore"):
        t = np.where(se > 0, d / np.where(se > 0, se, 1.0), 0.0)
        df = np.where(se > 0, se**4 / ((sg**2 / n) ** 2 / (n - 1) + (sl**2 / m) ** 2 / (m - 1) + 1e-300), np.nan)
    # 1e-12 J: t = 0, where both codes are exactly at rest (as criteria() of the test)
    return {"mg": mg, "ml": ml, "sg": sg, "sl": sl, "d": d, "t": t, "df": df,
            "out_lig": ~(np.abs(d) <= 2 * sl + 1e-12), "out_gf": ~(np.abs(d) <= 2 * sg + 1e-12)}


def ke_statistics(ref: dict, seeds: list[str], key: str = "ke_translational") -> dict:
    """The KE criterion of the cross-check on ``seeds`` (both directions), the Welch t of the difference of the means at
    every grid time, what two identical codes would give by chance, and an exact permutation test.

    * chance: for identical codes, mean_gf - mean_lig = sigma sqrt(2/n) Z and s_other = sigma sqrt(chi2_{n-1} /
      (n - 1)) are independent, so P(|diff| > 2 s_other) = P(|t_{n-1}| > sqrt(2 n)) at each grid time; the
      expected number of such times is that times the number of times, whatever their correlation (which only
      makes the exceedances come in clusters).
    * permutation: the same packing starts both codes' run of a seed, so under "the codes are the same" the two
      runs of a seed are exchangeable: all 2^n swaps of grainflow/LIGGGHTS within the seed pairs give the exact
      null distribution of any statistic over the correlated grid times (count outside 2 sigma, max |t|).
    """
    g = np.array([ref["seeds"][s]["grainflow"][key] for s in seeds], float)
    lg = np.array([ref["seeds"][s]["liggghts"][key] for s in seeds], float)
    n, grid = len(seeds), np.array(ref["grid_t"])
    c = _ke_compare(g, lg)
    at = np.abs(c["t"])
    obs = {"n_out_lig": int(c["out_lig"].sum()), "n_out_gf": int(c["out_gf"].sum()), "max_abs_t": float(at.max()),
           "n_t2": int((at > 2).sum()), "n_t3": int((at > 3).sum())}
    null = {k: [] for k in obs}
    for flips in itertools.product((False, True), repeat=n):
        f = np.array(flips)[:, None]
        q = _ke_compare(np.where(f, lg, g), np.where(f, g, lg))
        aq = np.abs(q["t"])
        for k, v in (("n_out_lig", q["out_lig"].sum()), ("n_out_gf", q["out_gf"].sum()), ("max_abs_t", aq.max()),
                     ("n_t2", (aq > 2).sum()), ("n_t3", (aq > 3).sum())):
            null[k].append(float(v))
    p_2sig = 2 * student_t_sf(math.sqrt(2 * n), n - 1)
    df = float(np.nanmedian(c["df"][1:]))
    rel = np.where(c["ml"] > 0, c["d"] / np.where(c["ml"] > 0, c["ml"], 1.0), 0.0)
    return {"n": n, "grid": grid, **c, "rel": rel, "obs": obs,
            "null_mean": {k: float(np.mean(v)) for k, v in null.items()},
            "p_perm": {k: float(np.mean(np.array(v) >= obs[k] - 1e-12)) for k, v in null.items()},
            "n_perm": len(null["n_t2"]), "p_2sigma": p_2sig, "expect_2sigma": p_2sig * grid.size,
            "welch_df": df, "expect_t2": 2 * student_t_sf(2.0, df) * grid.size,
            "expect_t3": 2 * student_t_sf(3.0, df) * grid.size}


def ke_statistics_lines(ref: dict, seeds: list[str]) -> list[str]:
    k = ke_statistics(ref, seeds)
    grid, lines = k["grid"], []
    for name, out, sig in (("sigma_lig", k["out_lig"], k["sl"]), ("sigma_gf", k["out_gf"], k["sg"])):
        z = np.abs(k["d"])[1:] / sig[1:]
        lines.append(f"KE ({k['n']} seeds): |mean_gf - mean_lig| <= 2 {name} at {int((~out).sum())} of {out.size} "
                     f"grid times (outside at t = {', '.join(f'{t:.3f}' for t in grid[out]) or 'none'} s; "
                     f"diff/mean_lig there {', '.join(f'{r * 100:+.0f}%' for r in k['rel'][out]) or '-'}); largest "
                     f"|diff|/{name} = {z.max():.2f} at t = {grid[1:][int(np.argmax(z))]:.3f} s; within 1 {name} at "
                     f"{int((np.abs(k['d']) <= sig + 1e-12).sum())}")
    at = np.abs(k["t"])
    o, nm, pp = k["obs"], k["null_mean"], k["p_perm"]
    lines.append(f"  Welch t: |t| > 2 at {o['n_t2']}, > 3 at {o['n_t3']} of {grid.size} (max {o['max_abs_t']:.2f} at "
                 f"t = {grid[int(np.argmax(at))]:.3f} s; |t| > 2 at {', '.join(f'{t:.3f}' for t in grid[at > 2])}); "
                 f"identical codes: {k['expect_t2']:.1f} and {k['expect_t3']:.1f} expected (median Welch df "
                 f"{k['welch_df']:.1f}), outside 2 sigma_other {k['expect_2sigma']:.1f} expected per direction "
                 f"(P = {k['p_2sigma']:.4f} per time)")
    lines.append(f"  exact permutation over the {k['n_perm']} within-seed swaps: outside 2 sigma_lig {o['n_out_lig']} "
                 f"(null mean {nm['n_out_lig']:.1f}, p = {pp['n_out_lig']:.3f}); outside 2 sigma_gf {o['n_out_gf']} "
                 f"({nm['n_out_gf']:.1f}, p = {pp['n_out_gf']:.3f}); max |t| {o['max_abs_t']:.2f} ({nm['max_abs_t']:.2f}, "
                 f"p = {pp['max_abs_t']:.3f}); |t| > 2 at {o['n_t2']} ({nm['n_t2']:.1f}, p = {pp['n_t2']:.3f}); "
                 f"|t| > 3 at {o['n_t3']} ({nm['n_t3']:.1f}, p = {pp['n_t3']:.3f})")
    return lines


def subset_stats(ref: dict, code: str, seeds: list[str], key: str) -> dict:
    return stats([ref["seeds"][s][code][key] for s in seeds])


def report(data: Path = DATA) -> str:
    """Markdown tables of reference.json (docs/collapse-liggghts.md)."""
    ref = json.loads((data / "reference.json").read_text())
    te = ref["setup"]["t_end"]
    keys = (("runout_late", f"run-out (median tip {te - RUNOUT_WINDOW:g}-{te:g} s) [cm]", 100.0),
            ("runout", f"x_tip at {te:g} s [cm]", 100.0), ("tip_range_late", "tip range, last 0.1 s [mm]", 1e3),
            ("x_toe", "toe [cm]", 100.0), ("top", "top angle [deg]", 1.0), ("foot", "foot angle [deg]", 1.0),
            ("slope", "fast slope [deg]", 1.0), ("height_above_layer", "final height above layer [cm]", 100.0),
            ("ke_end_over_peak", f"KE({te:g} s)/KE peak", 1.0), ("ke_t_end_over_peak", "translational only", 1.0))
    fmt = lambda v, f: "–" if v is None else (f"{v * f:.2e}" if f == 1.0 and abs(v) < 0.1 else f"{v * f:.2f}")  # noqa: E731
    lines = ["| seed | code | " + " | ".join(k[1] for k in keys) + " | n moving (> 1 cm/s) | KE ahead of tip |"
             " KE peak [mJ] | t(KE peak) [s] |", "|---|---|" + "---|" * (len(keys) + 4)]
    for seed, r in ref["seeds"].items():
        for code in ("grainflow", "liggghts"):
            c = r[code]
            lines.append(f"| {seed} | {code} | " + " | ".join(fmt(c[k], f) for k, _, f in keys)
                         + f" | {c['n_moving']} | {c['ke_end_ahead_frac']:.2f} | {c['ke_peak'] * 1e3:.3f} |"
                         f" {c['t_ke_peak']:.3f} |")
    for code in ("grainflow", "liggghts"):
        st = ref[f"stats_{code}"]
        lines.append(f"| mean ± sd | {code} | " + " | ".join(
            f"{fmt(st[k]['mean'], f)} ± {fmt(st[k]['std'], f)}" if k in st else "" for k, _, f in keys)
            + " | | | | |")
    # The issue's criteria (tests/python/test_collapse_liggghts.py, criteria()), both ways round: on the first
    # study's 5 seeds (history) and on all seeds of the reference.
    g, lg = ref["stats_grainflow"], ref["stats_liggghts"]
    seeds = sorted(ref["seeds"], key=int)
    subsets = [seeds[:5], seeds] if len(seeds) > 5 else [seeds]
    for sub in subsets:
        lines += [""] + ke_statistics_lines(ref, sub)
    if len(seeds) > 5:
        lines.append(f"\nThe first 5 seeds ({', '.join(seeds[:5])}) alone:")
        for k, tol in (("runout_late", D_P), ("top", 1.0), ("foot", 1.0), ("slope", 1.0), ("x_toe", D_P),
                       ("height_above_layer", D_P)):
            lines.append(_compare_line(k, subset_stats(ref, "grainflow", seeds[:5], k),
                                       subset_stats(ref, "liggghts", seeds[:5], k), tol))
        lines.append(f"\nAll {len(seeds)} seeds:")
    lines.append("")
    for k, tol in (("runout_late", D_P), ("runout", D_P), ("x_toe", D_P), ("top", 1.0), ("foot", 1.0),
                   ("slope", 1.0), ("height_above_layer", D_P)):
        lines.append(_compare_line(k, g[k], lg[k], tol))
    # Isolated spheres rolling on the frozen layer in the late sheet (sheet_deceleration), pooled over the seeds.
    for code in ("grainflow", "liggghts"):
        sd = [r[code]["sheet_decel"] for r in ref["seeds"].values()]
        n = np.array([x["n"] for x in sd], float)
        m = np.array([x["mean"] for x in sd], float)
        se = np.array([x["sem"] for x in sd], float)
        lines.append(f"sheet deceleration {code} (t >= {SHEET_T0} s): pooled {np.sum(n * m) / n.sum():.3f} +- "
                     f"{math.sqrt(np.sum((n * se) ** 2)) / n.sum():.3f} m/s^2 (n = {int(n.sum())}); per seed "
                     + ", ".join(f"{x:.2f}" for x in m))
    for kind in ("rolling", "bouncing"):
        rl = ref.get(kind)
        if not rl:
            continue
        t = np.array(rl["t"])
        lines.append(f"\n{kind} check ({rl['n']} spheres, v0 = {rl['v0']} m/s on the frozen layer):")
        for tt in (0.01, 0.02, 0.05, 0.1, 0.2, 0.3, 0.4, 0.5):
            k = int(np.argmin(np.abs(t - tt)))
            if abs(t[k] - tt) < 1e-6:
                ke = (f"; KE {rl['grainflow']['ke'][k] * 1e6:.2f} / {rl['liggghts']['ke'][k] * 1e6:.2f} uJ"
                      if "ke" in rl["grainflow"] else "")
                lines.append(f"  t = {tt:.2f} s: max distance {rl['max'][k]:.2e} m; mean speed grainflow "
                             f"{rl['grainflow']['mean_speed'][k]:.4f}, LIGGGHTS {rl['liggghts']['mean_speed'][k]:.4f} m/s;"
                             f" mean x {rl['grainflow']['mean_x'][k] * 100:.2f} / {rl['liggghts']['mean_x'][k] * 100:.2f} cm"
                             + ke)
    for ts in SNAPSHOT_TS:
        snap = f"t{ts:g}"
        if snap not in g:
            continue
        lines.append(f"\nThe same runs at t = {ts:g} s (reduced as if stopped there):")
        for k, tol in (("runout_late", D_P), ("runout", D_P), ("x_toe", D_P), ("top", 1.0), ("foot", 1.0),
                       ("slope", 1.0), ("height_above_layer", D_P)):
            lines.append(_compare_line(k, g[snap][k], lg[snap][k], tol))
        lines.append(f"per seed (grainflow / LIGGGHTS) runout_late at {ts:g} s [cm]: " + "; ".join(
            f"{s}: {r['grainflow'][snap]['runout_late'] * 100:.2f} / {r['liggghts'][snap]['runout_late'] * 100:.2f}"
            for s, r in ref["seeds"].items()) + "; KE/peak " + "; ".join(
            f"{r['grainflow'][snap]['ke_end_over_peak']:.1e} / {r['liggghts'][snap]['ke_end_over_peak']:.1e}"
            for r in ref["seeds"].values()))
    # Early agreement: divergence of grainflow from LIGGGHTS per seed, and the yardsticks of packing 1.
    td = np.array(ref["divergence_t"])
    pick = [k for k, t in enumerate(td) if round(t * 1e3) in (1, 2, 3, 4, 5, 7, 10, 20, 30, 50, 100, 200, 500, 1000)]
    lines += ["", "| t [ms] | " + " | ".join(f"seed {k} rms / max [m]" for k in ref["seeds"]) + " |",
              "|---|" + "---|" * len(ref["seeds"])]
    for k in pick:
        lines.append(f"| {td[k] * 1e3:.0f} | " + " | ".join(
            f"{r['divergence_rms'][k]:.1e} / {r['divergence_max'][k]:.1e}" for r in ref["seeds"].values()) + " |")
    sens = ref.get("sensitivity")
    if sens:
        names = [n for n in sens if n != "seed"]
        ns = len(sens[names[0]]["rms"])
        lines += ["", "| t [ms] | " + " | ".join(f"{n} rms / max [m]" for n in names) + " |",
                  "|---|" + "---|" * len(names)]
        for k in pick:
            if k < ns:
                lines.append(f"| {td[k] * 1e3:.0f} | " + " | ".join(
                    f"{sens[n]['rms'][k]:.1e} / {sens[n]['max'][k]:.1e}" for n in names) + " |")
    return "\n".join(lines)


#: Time of the committed LIGGGHTS state used by the default-tier test [s].
EARLY_TEST_T = 0.003


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("what", choices=["packings", "liggghts", "grainflow", "extend", "rolling", "bouncing",
                                     "sensitivity", "reduce", "forces", "report", "split", "all"])
    ap.add_argument("--work", type=Path, default=Path(os.environ.get("GF_LIG_WORK", "/tmp/gf_liggghts_collapse")))
    ap.add_argument("--seeds", type=int, nargs="*", default=list(SEEDS))
    ap.add_argument("--t-end", type=float, default=T_END,
                    help=f"collapse duration [s] (default {T_END}: the first study); runs and reduction follow it")
    ap.add_argument("--code", choices=["liggghts", "grainflow"], nargs="*", default=["liggghts", "grainflow"],
                    help="extend: which codes' runs to continue to --t-end")
    ap.add_argument("--data", type=Path, default=DATA, help="where reduce writes and report reads reference.json")
    a = ap.parse_args()
    set_t_end(a.t_end)
    a.work.mkdir(parents=True, exist_ok=True)
    if a.what in ("packings", "all"):
        info = [build_packing(s, a.work) for s in a.seeds]
        (a.work / "packings.json").write_text(json.dumps(info, indent=1))
    if a.what in ("liggghts", "all"):
        for s in a.seeds:
            run_liggghts(s, a.work)
            save_run(a.work / f"liggghts_{s}.npz", read_liggghts(a.work / f"liggghts_{s}"))
    if a.what in ("grainflow", "all"):
        for s in a.seeds:
            save_run(a.work / f"grainflow_{s}.npz", run_grainflow(s, a.work, checkpoint=True))
    if a.what == "extend":
        for s in a.seeds:
            for code in a.code:
                extend_run(s, a.work, code)
    if a.what in ("rolling", "bouncing"):
        r = rolling_check(a.work, a.seeds[0], a.what)
        dv = r["divergence"]
        for k in range(0, len(dv["t"]), 10):
            print(f"t = {dv['t'][k]:.3f} s: max distance {dv['max'][k]:.2e} m; mean speed grainflow "
                  f"{r['grainflow']['mean_speed'][k]:.4f}, LIGGGHTS {r['liggghts']['mean_speed'][k]:.4f} m/s")
    if a.what in ("forces", "all"):
        (a.work / "forces.json").write_text(json.dumps(check_forces(a.work, a.seeds[0])))
    if a.what in ("sensitivity", "all"):
        sensitivity(a.work, a.seeds[0])
    if a.what in ("reduce", "all"):
        a.data.mkdir(parents=True, exist_ok=True)
        reduce_all(a.work, a.seeds, a.data)
    if a.what in ("report", "all"):
        print(report(a.data))
    if a.what == "split":
        print(ke_split_table(a.work, a.seeds))


if __name__ == "__main__":
    main()
