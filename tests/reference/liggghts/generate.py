#!/usr/bin/env python3
"""Generate the few-particle LIGGGHTS 3.8 reference cases for grainflow's DEM tests.

For every case this script
  1. writes the LIGGGHTS input  tests/reference/liggghts/in.<case>  and data file  data.<case>
     (both committed, so the run can be repeated by hand: `liggghts -in in.<case>` in that folder),
  2. runs LIGGGHTS (Debian package `liggghts`, 3.8.0) in a scratch folder,
  3. converts its dump to  tests/data/liggghts/<case>/trajectory.csv  and writes
     tests/data/liggghts/<case>/setup.json  (the complete set-up in SI, see README.md).

Usage:  python3 tests/reference/liggghts/generate.py [case ...]      (default: all cases)
Needs:  the `liggghts` executable on PATH (apt-get install -y liggghts).

The contact model is the one of docs/theory/contact.md §1: pair_style gran model hertz tangential history
rolling_friction epsd2 (tangential_damping on, limitForce off: the LIGGGHTS defaults), fix wall/gran with the
same model for primitive planes, fix nve/sphere. Material type 1 = glass (Plenker (2020), Table 5.3, 3 mm), type 2 = the
wall material chosen here (a plexiglas-like solid, see WALL below).
"""
import json
import math
import os
import shutil
import subprocess
import sys
import tempfile
from pathlib import Path

HERE = Path(__file__).resolve().parent
ROOT = HERE.parents[2]
DATA = ROOT / "tests" / "data" / "liggghts"

GLASS = {"density": 2500.0, "youngs_modulus": 2149.4e6, "poisson_ratio": 0.3}
# Wall material (type 2), our choice: plexiglas-like E and nu; its density is never used (walls do not move).
WALL = {"density": 1190.0, "youngs_modulus": 3.2e9, "poisson_ratio": 0.35}
R3 = 1.5e-3  # m, radius of the 3 mm glass spheres

# LIGGGHTS settings common to every case (recorded in setup.json["liggghts"]).
SKIN = 0.75e-3  # m = 0.5 r_p, docs/theory/integration.md §2.3


def pair_table(pp, pw, ww=None):
    """Symmetric 2x2 table for types (1 glass, 2 wall): [[11, 12], [21, 22]]."""
    return [[pp, pw], [pw, pp if ww is None else ww]]


# ---------------------------------------------------------------------------------------------------------
# Case definitions. Positions in m, velocities in m/s, angular velocities in 1/s.
# ---------------------------------------------------------------------------------------------------------
def case_sphere_sphere():
    # (a) oblique sphere-sphere impact with spins in all three axes; gravity off. Impact parameter 0.5 r
    # (in y) plus an out-of-plane velocity component, so normal, sliding, sticking and rolling all occur.
    return {
        "name": "sphere_sphere",
        "description": "oblique impact of two 3 mm glass spheres with spin, e = 0.84, gravity off",
        "restitution": pair_table(0.84, 0.84),
        "friction": pair_table(0.48, 0.48),
        "rolling_friction": pair_table(0.005, 0.005),
        "particles": [
            {"id": 1, "type": 1, "radius": R3, "position": [0.0, 0.0, 0.0],
             "velocity": [0.5, 0.05, 0.02], "angular_velocity": [0.0, 20.0, 60.0], "frozen": False},
            {"id": 2, "type": 1, "radius": R3, "position": [2 * R3 * math.cos(0.5236) + 1.0e-5,
                                                            2 * R3 * math.sin(0.5236), 0.0],
             "velocity": [-0.3, 0.0, 0.0], "angular_velocity": [-15.0, 0.0, -30.0], "frozen": False},
        ],
        "walls": [],
        "gravity": [0.0, 0.0, 0.0],
        "dt": 2.0e-7, "steps": 1500, "output_every": 5,
        "box": [[-0.01, 0.01], [-0.01, 0.01], [-0.01, 0.01]],
    }


def case_sphere_wall():
    # (b) a spinning sphere hits the plane z = 0 obliquely under gravity, bounces a few times (e = 0.7) and
    # ends in rolling contact (EPSD2 rolling resistance decelerates it).
    return {
        "name": "sphere_wall",
        "description": "3 mm glass sphere, oblique impact on a primitive plane z = 0 under gravity, "
                       "bouncing then rolling; particle-wall e = 0.7, mu = 0.4, mu_r = 0.007",
        "restitution": pair_table(0.84, 0.7),
        "friction": pair_table(0.48, 0.4),
        "rolling_friction": pair_table(0.005, 0.007),
        "particles": [
            {"id": 1, "type": 1, "radius": R3, "position": [0.0, 0.0, R3 + 2.0e-6],
             "velocity": [0.1, 0.03, -0.02], "angular_velocity": [5.0, -30.0, 10.0], "frozen": False},
        ],
        "walls": [{"kind": "plane", "point": [0.0, 0.0, 0.0], "normal": [0.0, 0.0, 1.0], "type": 2,
                   "liggghts": "primitive type 2 zplane 0.0"}],
        "gravity": [0.0, 0.0, -9.81],
        "dt": 5.0e-7, "steps": 20000, "output_every": 50,
        "box": [[-0.02, 0.02], [-0.02, 0.02], [-0.005, 0.02]],
    }


def case_frozen():
    # (c) a spinning sphere hits a frozen sphere (type 1, real mass, excluded from fix nve/sphere) obliquely.
    return {
        "name": "frozen",
        "description": "3 mm glass sphere hits a frozen 3 mm glass sphere (not integrated) obliquely, "
                       "e = 0.84, gravity off",
        "restitution": pair_table(0.84, 0.84),
        "friction": pair_table(0.48, 0.48),
        "rolling_friction": pair_table(0.005, 0.005),
        "particles": [
            {"id": 1, "type": 1, "radius": R3, "position": [-2 * R3 * math.cos(0.4) - 1.0e-5,
                                                            -2 * R3 * math.sin(0.4), 0.0],
             "velocity": [0.4, 0.0, 0.03], "angular_velocity": [10.0, -40.0, 25.0], "frozen": False},
            {"id": 2, "type": 1, "radius": R3, "position": [0.0, 0.0, 0.0],
             "velocity": [0.0, 0.0, 0.0], "angular_velocity": [0.0, 0.0, 0.0], "frozen": True},
        ],
        "walls": [],
        "gravity": [0.0, 0.0, 0.0],
        "dt": 2.0e-7, "steps": 1500, "output_every": 5,
        "box": [[-0.01, 0.01], [-0.01, 0.01], [-0.01, 0.01]],
    }


def case_cluster():
    # (d) ten spheres (radii 1.45-1.55 mm, so R* and m* differ per pair) in a tetrahedral heap on the plane
    # z = 0 under gravity. The six base spheres start in contact with the floor (overlap 1 um) and spheres
    # 1 and 2 with each other (overlap 1 um), all with sliding velocities and spins, so the set-up force
    # evaluation already sees contacts (this is what decides the history-at-set-up question, README.md).
    # The upper four fall onto the base; all settle with several simultaneous contacts.
    import random
    rng = random.Random(7)
    radii = [rng.uniform(1.45e-3, 1.55e-3) for _ in range(10)]
    pitch = 2 * 1.55e-3 + 2.0e-5
    h = pitch * math.sqrt(2.0 / 3.0)
    cells = [(0, 0.0, 0.0), (0, 1.0, 0.0), (0, 2.0, 0.0), (0, 0.5, 1.0), (0, 1.5, 1.0), (0, 1.0, 2.0),
             (1, 0.5, 1 / 3), (1, 1.5, 1 / 3), (1, 1.0, 4 / 3), (2, 1.0, 2 / 3)]
    parts = []
    for k, ((layer, a, b), r) in enumerate(zip(cells, radii)):
        x = [a * pitch, b * pitch * math.sqrt(3) / 2, r - 1.0e-6 if layer == 0 else
             1.55e-3 + layer * (h + 5.0e-5)]
        if k == 1:  # sphere 2 overlaps sphere 1 by 1 um
            x[0] = parts[0]["position"][0] + radii[0] + r - 1.0e-6
            x[2] = r - 1.0e-6
            x[1] = 0.0
        if layer == 0:
            v = [rng.uniform(-0.02, 0.02), rng.uniform(-0.02, 0.02), 0.0]
        else:
            v = [rng.uniform(-0.02, 0.02), rng.uniform(-0.02, 0.02), rng.uniform(-0.06, -0.04)]
        w = [rng.uniform(-20, 20), rng.uniform(-20, 20), rng.uniform(-20, 20)]
        parts.append({"id": k + 1, "type": 1, "radius": r, "position": x, "velocity": v,
                      "angular_velocity": w, "frozen": False})
    return {
        "name": "cluster",
        "description": "10 glass spheres (r = 1.45-1.55 mm) settling as a heap on the plane z = 0 under "
                       "gravity, contacts present at step 0; particle-particle e = 0.5, particle-wall e = 0.7",
        "restitution": pair_table(0.5, 0.7),
        "friction": pair_table(0.48, 0.4),
        "rolling_friction": pair_table(0.005, 0.007),
        "particles": parts,
        "walls": [{"kind": "plane", "point": [0.0, 0.0, 0.0], "normal": [0.0, 0.0, 1.0], "type": 2,
                   "liggghts": "primitive type 2 zplane 0.0"}],
        "gravity": [0.0, 0.0, -9.81],
        "dt": 5.0e-7, "steps": 20000, "output_every": 200,
        "box": [[-0.01, 0.02], [-0.01, 0.02], [-0.005, 0.02]],
    }


def case_cluster_cdt():
    # (e) case (d) with the CDT rolling model instead of EPSD2 (the benchmark's --rolling cdt variant).
    c = case_cluster()
    c.update(name="cluster_cdt", rolling="cdt",
             description=c["description"] + "; rolling_friction cdt instead of epsd2")
    return c


CASES = {c()["name"]: c for c in (case_sphere_sphere, case_sphere_wall, case_frozen, case_cluster,
                                  case_cluster_cdt)}


# ---------------------------------------------------------------------------------------------------------
def flat(table):
    return " ".join(repr(float(v)) for row in table for v in row)


def write_inputs(case):
    name = case["name"]
    parts = case["particles"]
    box = case["box"]
    data = [f"LIGGGHTS data file for case {name} (tests/reference/liggghts/generate.py)", "",
            f"{len(parts)} atoms", "2 atom types", ""]
    for lo_hi, ax in zip(box, "xyz"):
        data.append(f"{lo_hi[0]!r} {lo_hi[1]!r} {ax}lo {ax}hi")
    data += ["", "Atoms", ""]
    for p in parts:
        x = p["position"]
        data.append(f"{p['id']} {p['type']} {2 * p['radius']!r} {GLASS['density']!r} "
                    f"{x[0]!r} {x[1]!r} {x[2]!r}")
    data += ["", "Velocities", ""]
    for p in parts:
        v, w = p["velocity"], p["angular_velocity"]
        data.append(f"{p['id']} " + " ".join(repr(float(c)) for c in v + w))
    (HERE / f"data.{name}").write_text("\n".join(data) + "\n")

    g = case["gravity"]
    gmag = math.sqrt(sum(c * c for c in g))
    mobile = [p["id"] for p in parts if not p["frozen"]]
    lines = [
        f"# LIGGGHTS 3.8 reference case '{name}': {case['description']}",
        "# Generated by tests/reference/liggghts/generate.py; SI units throughout.",
        "atom_style granular",
        "atom_modify map array",
        "boundary f f f",
        "newton off",
        "communicate single vel yes",
        "units si",
        "hard_particles yes   # LIGGGHTS refuses E > 1e9 Pa in SI units without it (the wall has 3.2e9 Pa)",
        f"read_data data.{name}",
        f"neighbor {SKIN!r} bin",
        "neigh_modify delay 0 every 1 check yes",
        f"fix m1 all property/global youngsModulus peratomtype {GLASS['youngs_modulus']!r} "
        f"{WALL['youngs_modulus']!r}",
        f"fix m2 all property/global poissonsRatio peratomtype {GLASS['poisson_ratio']!r} "
        f"{WALL['poisson_ratio']!r}",
        f"fix m3 all property/global coefficientRestitution peratomtypepair 2 {flat(case['restitution'])}",
        f"fix m4 all property/global coefficientFriction peratomtypepair 2 {flat(case['friction'])}",
        f"fix m5 all property/global coefficientRollingFriction peratomtypepair 2 "
        f"{flat(case['rolling_friction'])}",
        f"pair_style gran model hertz tangential history rolling_friction {case.get('rolling', 'epsd2')}",
        "pair_coeff * *",
        f"timestep {case['dt']!r}",
    ]
    for k, wall in enumerate(case["walls"]):
        lines.append(f"fix wall{k} all wall/gran model hertz tangential history rolling_friction "
                     f"{case.get('rolling', 'epsd2')} "
                     f"{wall['liggghts']}")
    if gmag > 0:
        lines.append(f"fix grav all gravity {gmag!r} vector {g[0] / gmag!r} {g[1] / gmag!r} {g[2] / gmag!r}")
    if len(mobile) == len(parts):
        lines.append("fix integr all nve/sphere")
    else:
        lines.append("group mobile id " + " ".join(str(i) for i in mobile))
        lines.append("fix integr mobile nve/sphere   # the other particles are frozen: never integrated")
    lines += [
        f"dump d all custom {case['output_every']} dump.{name} id type x y z vx vy vz omegax omegay omegaz "
        "fx fy fz tqx tqy tqz",
        "dump_modify d sort id format \"%d %d" + " %.17g" * 15 + "\"",
        "thermo_style custom step atoms ke cpu",
        "thermo 1000",
        f"run {case['steps']}",
    ]
    (HERE / f"in.{name}").write_text("\n".join(lines) + "\n")


COLS = ["id", "type", "x", "y", "z", "vx", "vy", "vz", "wx", "wy", "wz", "fx", "fy", "fz", "tx", "ty", "tz"]


def convert_dump(dump_path, csv_path):
    out = ["step," + ",".join(c for c in COLS if c != "type")]
    lines = dump_path.read_text().splitlines()
    i = 0
    while i < len(lines):
        assert lines[i] == "ITEM: TIMESTEP", lines[i]
        step = int(lines[i + 1])
        n = int(lines[i + 3])
        assert lines[i + 8].startswith("ITEM: ATOMS")
        for row in lines[i + 9:i + 9 + n]:
            f = row.split()
            out.append(f"{step}," + ",".join([f[0]] + f[2:]))
        i += 9 + n
    csv_path.write_text("\n".join(out) + "\n")


def liggghts_version():
    try:
        return subprocess.run(["dpkg-query", "-W", "-f=${Version}", "liggghts"], capture_output=True,
                              text=True).stdout.strip() or "unknown"
    except OSError:
        return "unknown"


def setup_json(case):
    return {
        "case": case["name"],
        "description": case["description"],
        "units": "SI",
        "generated_by": "tests/reference/liggghts/generate.py",
        "liggghts_package": "liggghts " + liggghts_version() + " (LIGGGHTS-PUBLIC 3.8.0)",
        "materials": {"1": dict(GLASS, name="glass (3 mm, docs/collapse.md §3)"),
                      "2": dict(WALL, name="wall (plexiglas-like; density unused)")},
        "pair": {"restitution": case["restitution"], "friction": case["friction"],
                 "rolling_friction": case["rolling_friction"],
                 "note": "tables indexed [type_i - 1][type_j - 1]; particle-wall entries use the wall type"},
        "particles": case["particles"],
        "walls": [{k: v for k, v in w.items() if k != "liggghts"} | {"liggghts_fix": w["liggghts"]}
                  for w in case["walls"]],
        "rolling_model": case.get("rolling", "epsd2"),
        "gravity": case["gravity"],
        "dt": case["dt"],
        "steps": case["steps"],
        "output_every": case["output_every"],
        "liggghts": {
            "pair_style": "gran model hertz tangential history rolling_friction " + case.get("rolling", "epsd2"),
            "wall_fix": "wall/gran model hertz tangential history rolling_friction "
                        + case.get("rolling", "epsd2") + " primitive",
            "tangential_damping": "on (default)", "limitForce": "off (default)",
            "integrator": "fix nve/sphere on the non-frozen particles",
            "skin": SKIN, "neighbor": f"neighbor {SKIN!r} bin; neigh_modify delay 0 every 1 check yes",
            "newton": "off", "communicate": "single vel yes", "boundary": "f f f",
            "box": case["box"], "hard_particles": "yes",
            "processors": 1,
        },
        "trajectory": {
            "file": "trajectory.csv",
            "columns": "step,id,x,y,z,vx,vy,vz,wx,wy,wz,fx,fy,fz,tx,ty,tz",
            "meaning": "state at the END of the step (after the second half kick); f and t are the total "
                       "force and torque on the particle computed in that step (contacts + gravity); step 0 "
                       "is the initial state with the forces of the set-up evaluation",
            "precision": "%.17g (round-trip double)",
        },
    }


def run_case(name):
    case = CASES[name]()
    write_inputs(case)
    out_dir = DATA / name
    out_dir.mkdir(parents=True, exist_ok=True)
    with tempfile.TemporaryDirectory() as tmp:
        for f in (f"in.{name}", f"data.{name}"):
            shutil.copy(HERE / f, tmp)
        res = subprocess.run(["liggghts", "-in", f"in.{name}"], cwd=tmp, capture_output=True, text=True)
        if res.returncode != 0 or "ERROR" in res.stdout:
            sys.stderr.write(res.stdout[-3000:] + res.stderr[-3000:])
            raise SystemExit(f"LIGGGHTS failed for case {name}")
        convert_dump(Path(tmp) / f"dump.{name}", out_dir / "trajectory.csv")
    (out_dir / "setup.json").write_text(json.dumps(setup_json(case), indent=2) + "\n")
    print(f"{name}: {out_dir / 'trajectory.csv'}")


if __name__ == "__main__":
    if shutil.which("liggghts") is None:
        raise SystemExit("liggghts not found: apt-get install -y liggghts")
    for n in (sys.argv[1:] or list(CASES)):
        run_case(n)
