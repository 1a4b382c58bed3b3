"""Set-up helpers of the column-collapse study: the gate laws and the fixed bottom layer.

The gate laws are docs/collapse.md §5 (Eqs. 6.8–6.10 of the dissertation, with the
corrected switch time t_s = 0.087 s, errata 3); the fixed layer is the rough bottom of docs/collapse.md §4
step 2. The case files under ``cases/collapse_*`` are written from these functions (the tests
check that they agree), and the analysis uses the gate position to report gate gaps.
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np

__all__ = [
    "FAST_GATE",
    "SUBMERGED_GATE",
    "gate_speed",
    "gate_position",
    "gate_pieces",
    "case_gate_start",
    "fixed_layer_positions",
    "write_fixed_layer_csv",
]

#: Fast dry gate law, Eq. 6.9 (docs/collapse.md §5): v = c2 τ² + c1 τ + c0 [m/s] for τ < t_s [s], then v_plateau.
FAST_GATE = {"coefficients": (0.3443, 8.108, -32.7), "t_s": 0.087, "v_plateau": 0.8}
#: Submerged gate law, Eq. 6.10 (docs/collapse.md §5).
SUBMERGED_GATE = {"coefficients": (0.1786, 26.66, -147.87), "t_s": 0.09, "v_plateau": 1.38}


def gate_speed(tau, law: dict = FAST_GATE):
    """Speed of the gate foot along +z.

    Parameters
    ----------
    tau : float or ndarray, s
        Time since the gate started moving (zero speed for tau < 0).
    law : dict, optional (default is FAST_GATE)
        ``coefficients`` (c0, c1, c2) of the speed polynomial [m/s, m/s², m/s³], switch time ``t_s`` [s]
        and plateau speed ``v_plateau`` [m/s].

    Returns
    -------
    float or ndarray, m/s

    Examples
    --------
    >>> round(float(gate_speed(0.087)), 3)  # plateau reached at the corrected t_s (docs/collapse.md §5)
    0.8
    """
    tau = np.asarray(tau, float)
    c0, c1, c2 = law["coefficients"]
    v = np.where(tau < law["t_s"], c0 + c1 * tau + c2 * tau**2, law["v_plateau"])  # Eq. 6.9 / 6.10
    return np.where(tau < 0.0, 0.0, v)


def gate_position(tau, law: dict = FAST_GATE):
    """Rise of the gate foot above its initial height.

    Parameters
    ----------
    tau : float or ndarray, s
        Time since the gate started moving.
    law : dict, optional (default is FAST_GATE)
        See :func:`gate_speed`.

    Returns
    -------
    float or ndarray, m
        ``z = c0 τ + c1 τ²/2 + c2 τ³/3`` for τ < t_s (Eq. 6.8), then ``z(t_s) + v_plateau (τ − t_s)``.

    Examples
    --------
    >>> round(float(gate_position(0.087)) * 100, 2)  # cm; docs/collapse.md §5 gives 5.35 cm
    5.35
    """
    tau = np.asarray(tau, float)
    c0, c1, c2 = law["coefficients"]
    ts = law["t_s"]

    def poly(s):
        return c0 * s + c1 * s**2 / 2 + c2 * s**3 / 3  # Eq. 6.8 (integral of Eq. 6.9)

    z = np.where(tau < ts, poly(tau), poly(ts) + law["v_plateau"] * (tau - ts))
    return np.where(tau < 0.0, 0.0, z)


def gate_pieces(t_start: float, law: dict = FAST_GATE) -> list[dict]:
    """The gate law as ``motion.pieces`` of a case file (speed polynomials in absolute time).

    Parameters
    ----------
    t_start : float, s
        Absolute time at which the gate starts to move (after the settling phase).
    law : dict, optional (default is FAST_GATE)
        See :func:`gate_speed`.

    Returns
    -------
    list of dict
        Two pieces ``{t0, t1, coefficients}``: the parabola expanded in absolute time t
        (c(t − t_start) = Σ b_k t^k), then the plateau up to ``inf``.
    """
    c0, c1, c2 = law["coefficients"]
    tg = float(t_start)
    b = [c0 - c1 * tg + c2 * tg * tg, c1 - 2.0 * c2 * tg, c2]  # binomial expansion of c(t - tg)
    return [{"t0": tg, "t1": tg + law["t_s"], "coefficients": b},
            {"t0": tg + law["t_s"], "t1": math.inf, "coefficients": [law["v_plateau"]]}]


def case_gate_start(case: dict, name: str = "gate") -> float | None:
    """Absolute time [s] at which the wall called ``name`` starts to move, or None if it never does."""
    for w in case.get("walls", []):
        if w.get("name") != name:
            continue
        m = w.get("motion", {})
        if m.get("kind") == "constant":
            return 0.0
        if m.get("kind") == "polynomial" and m.get("pieces"):
            return float(min(p["t0"] for p in m["pieces"]))
        return None
    return None


def fixed_layer_positions(length: float, width: float, d_p: float, *, seed: int, number_density: float = 0.7,
                          z_max: float | None = None, max_attempts: int = 400) -> np.ndarray:
    """Random rough bottom layer, periodic in y (docs/collapse.md §4 step 2, replacement).

    Random sequential addition of spheres with centres uniform in x ∈ [r, L − r], y ∈ [0, W)
    (periodic) and z ∈ [r, z_max], without overlaps (periodic images included).

    Parameters
    ----------
    length : float, m
        Extent L of the floor along x.
    width : float, m
        Periodic slice depth W along y.
    d_p : float, m
        Particle diameter.
    seed : int
        Seed of the placement (numpy PCG64).
    number_density : float, 1/d_p², optional (default is 0.7)
        Target number of spheres per floor area d_p². A settled random packing cut at centre
        height d_p holds about 0.6 (bulk φ = 0.6, slab of centres r thick) to 0.9 (a dense
        monolayer at the floor) per d_p²; random addition in the slab jams near 0.72, so 0.7
        is the densest value it reaches reliably.
    z_max : float, m, optional (default is d_p, the reference study's cut "centre above 1.0 d_p deleted")
        Highest centre height.
    max_attempts : int, optional (default is 400)
        Candidate draws per sphere before the placement stops short of the target.

    Returns
    -------
    ndarray (n, 3), m
        Centres; n may fall short of the target when random addition jams (it is reported by
        the caller, never silently padded).
    """
    r = 0.5 * d_p
    z_max = d_p if z_max is None else float(z_max)
    n_target = int(round(number_density * length * width / d_p**2))
    rng = np.random.Generator(np.random.PCG64(seed))
    ny = max(1, int(width // d_p))
    cell_y = width / ny
    nx = max(1, int(length // d_p))
    cell_x = length / nx
    grid: dict[tuple[int, int], list[int]] = {}
    pts: list[np.ndarray] = []
    attempts = 0
    while len(pts) < n_target and attempts < max_attempts * n_target:
        attempts += 1
        p = np.array([r + (length - 2 * r) * rng.random(), width * rng.random(), r + (z_max - r) * rng.random()])
        ix, iy = int(p[0] // cell_x), int(p[1] // cell_y) % ny
        ok = True
        for dx in (-1, 0, 1):
            for dy in (-1, 0, 1):
                for j in grid.get((ix + dx, (iy + dy) % ny), ()):
                    q = pts[j]
                    ddy = p[1] - q[1]
                    ddy -= width * round(ddy / width)  # nearest periodic image in y
                    if (p[0] - q[0]) ** 2 + ddy**2 + (p[2] - q[2]) ** 2 < d_p**2:
                        ok = False
                        break
                if not ok:
                    break
            if not ok:
                break
        if ok:
            grid.setdefault((ix, iy), []).append(len(pts))
            pts.append(p)
    return np.array(pts).reshape(-1, 3)


def write_fixed_layer_csv(path: str | Path, x: np.ndarray, d_p: float, *, comment: str = "") -> Path:
    """Write layer centres as a grainflow particle CSV (``x,y,z,radius`` in m)."""
    path = Path(path)
    lines = [f"# {ln}" for ln in comment.splitlines()] + ["x,y,z,radius"]
    lines += [f"{p[0]:.9g},{p[1]:.9g},{p[2]:.9g},{0.5 * d_p:.9g}" for p in x]
    path.write_text("\n".join(lines) + "\n")
    return path
