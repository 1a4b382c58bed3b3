"""Single-sphere settling from rest: terminal velocity and the acceleration phase.

The oracle of docs/settling.md §6 and §6 for the coupled settling runs: a sphere released from
rest in fluid at rest obeys

    (m_p + c_VM m_f) dv/dt = (m_p − m_f) g − F_drag(v)      (buoyancy on; m_f = ρ_f V_p)

with the drag law chosen by name, evaluated by the engine's own kernel (``grainflow._engine.drag_coefficient``,
the one implementation of every law; Model-A convention, α_f = 1 by default). ``"stokes"`` (F = 3π μ d v) is a
reference law of this module only. The tests check the engine's laws against an independent implementation
(``tests/python/drag_oracle.py``) and against published tables.

Functions are verbs: :func:`drag_coefficient`, :func:`terminal_velocities`, :func:`terminal_velocity`,
:func:`settle`.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

from grainflow.case import schema as _schema

__all__ = [
    "DRAG_LAWS",
    "SettlingResult",
    "drag_coefficient",
    "terminal_velocities",
    "terminal_velocity",
    "settle",
]

#: Laws of the engine's registry (``coupling.drag``), plus the reference ``"stokes"``.
DRAG_LAWS = _schema.DRAG_LAWS + ("stokes",)


def _engine():
    from grainflow import _engine as e

    return e


def drag_coefficient(law: str, d_p: float, w: float, *, alpha_f: float = 1.0, rho_f: float = 1000.0,
                     mu_f: float = 1e-3, model: str = "A") -> float:
    """Per-particle drag coefficient K_p with F_D = K_p (u − v_p).

    Parameters
    ----------
    law : str
        One of :data:`DRAG_LAWS`.
    d_p : float, m
        Particle diameter.
    w : float, m/s
        Slip magnitude |u − v_p| (≥ 0).
    alpha_f : float, -, optional (default is 1.0)
        Void fraction at the particle; each law clamps it as docs/theory/drag.md §5.9.
    rho_f : float, kg/m^3, optional (default is 1000.0)
    mu_f : float, Pa s, optional (default is 1e-3)
    model : {"A", "B"}, optional (default is "A")
        VANS model type; Model B divides by the law's α_f (docs/settling.md §6).

    Returns
    -------
    float, kg/s
    """
    if law not in DRAG_LAWS:
        raise ValueError(f"law = {law!r} is out of range: allowed one of {', '.join(DRAG_LAWS)}")
    if not d_p > 0.0:
        raise ValueError(f"d_p = {d_p} m is out of range: allowed > 0 (m)")
    if not w >= 0.0:
        raise ValueError(f"w = {w} m/s is out of range: allowed >= 0 (m/s)")
    if model not in ("A", "B"):
        raise ValueError(f"model = {model!r} is out of range: allowed one of A, B")
    if law == "stokes":
        k = 3.0 * math.pi * mu_f * d_p  # F = 3π μ d v, the reference law of this module
        return k / min(1.0, alpha_f) if model == "B" else k
    return float(_engine().drag_coefficient(law, d_p, w, alpha_f=alpha_f, rho_f=rho_f, mu_f=mu_f, model=model))


def _net_force(d_p: float, rho_p: float, rho_f: float, g: float, buoyancy: bool) -> float:
    vp = math.pi * d_p**3 / 6.0
    return ((rho_p - rho_f) if buoyancy else rho_p) * vp * g


def terminal_velocities(law: str, d_p: float, *, rho_p: float = 2500.0, rho_f: float = 1000.0,
                        nu_f: float = 1e-6, g: float = 9.81, buoyancy: bool = True, alpha_f: float = 1.0,
                        model: str = "A") -> list[float]:
    """All equilibria K_p(w) w = F_net, ascending [m/s] (docs/settling.md §6: scan a log grid, bisect).

    A discontinuous law (``koch_hill_printed``) may have several; its jump itself shows up as a sign change
    and is dropped when the force balance does not vanish there.
    """
    mu = rho_f * nu_f
    fnet = _net_force(d_p, rho_p, rho_f, g, buoyancy)

    def f(w: float) -> float:
        return drag_coefficient(law, d_p, w, alpha_f=alpha_f, rho_f=rho_f, mu_f=mu, model=model) * w - fnet

    lo, hi, n = 1e-7, 100.0, 4000
    roots = []
    x0, f0 = lo, f(lo)
    for k in range(1, n + 1):
        x1 = lo * (hi / lo) ** (k / n)
        f1 = f(x1)
        if (f0 < 0.0) != (f1 < 0.0):
            a, b, fa = x0, x1, f0
            for _ in range(200):
                m = 0.5 * (a + b)
                fm = f(m)
                if (fm < 0.0) == (fa < 0.0):
                    a, fa = m, fm
                else:
                    b = m
                if b - a <= 1e-15 * b:
                    break
            r = 0.5 * (a + b)
            # keep true equilibria, drop a jump of the law (|f| does not go to zero there)
            if abs(f(r)) < 1e-6 * fnet:
                roots.append(r)
        x0, f0 = x1, f1
    return roots


def terminal_velocity(law: str, d_p: float, **kw) -> float:
    """Terminal velocity reached from rest [m/s]: the lowest equilibrium (docs/settling.md §3 (a): start from rest)."""
    r = terminal_velocities(law, d_p, **kw)
    if not r:
        raise ValueError(f"no terminal velocity for law {law!r} at d_p = {d_p} m")
    return r[0]


@dataclass
class SettlingResult:
    """Outcome of :func:`settle`: terminal velocity, time and distance to ``fraction`` of it, and the path."""

    v_s: float  #: terminal velocity (from rest) [m/s]
    t_frac: float  #: time to reach fraction·v_s [s]
    z_frac: float  #: distance fallen by then [m]
    fraction: float
    t: list[float] = field(default_factory=list, repr=False)  #: [s]
    v: list[float] = field(default_factory=list, repr=False)  #: settling speed [m/s]
    z: list[float] = field(default_factory=list, repr=False)  #: distance fallen [m]


def settle(law: str, d_p: float, *, rho_p: float = 2500.0, rho_f: float = 1000.0, nu_f: float = 1e-6,
           g: float = 9.81, c_vm: float = 0.0, buoyancy: bool = True, fraction: float = 0.95,
           alpha_f: float = 1.0, model: str = "A", steps_per_tau: int = 2000) -> SettlingResult:
    """Integrate the settling of a sphere from rest with classical RK4 (docs/settling.md §6).

    ``(m_p + c_VM ρ_f V_p) dv/dt = F_net − K_p(v) v``, ``dz/dt = v``, fluid at rest, no Basset force.
    The step is τ/steps_per_tau with τ = (m_p + c_VM m_f) v_s/F_net, the relaxation time at the terminal
    velocity; the crossing of fraction·v_s is located by a Hermite (cubic) interpolant of v and z in the step.

    Returns
    -------
    SettlingResult
    """
    if not 0.0 < fraction < 1.0:
        raise ValueError(f"fraction = {fraction} is out of range: allowed (0, 1)")
    if not c_vm >= 0.0:
        raise ValueError(f"c_vm = {c_vm} is out of range: allowed >= 0")
    mu = rho_f * nu_f
    vp = math.pi * d_p**3 / 6.0
    m_eff = (rho_p + c_vm * rho_f) * vp  # added mass, docs/theory/forces.md §6.5
    fnet = _net_force(d_p, rho_p, rho_f, g, buoyancy)
    v_s = terminal_velocity(law, d_p, rho_p=rho_p, rho_f=rho_f, nu_f=nu_f, g=g, buoyancy=buoyancy,
                            alpha_f=alpha_f, model=model)

    def acc(v: float) -> float:
        return (fnet - drag_coefficient(law, d_p, abs(v), alpha_f=alpha_f, rho_f=rho_f, mu_f=mu, model=model) * v) / m_eff

    tau = m_eff * v_s / fnet
    dt = tau / steps_per_tau
    target = fraction * v_s
    t, v, z = 0.0, 0.0, 0.0
    ts, vs, zs = [t], [v], [z]
    a0 = acc(v)
    while v < target:
        k1v, k1z = a0, v
        k2v, k2z = acc(v + 0.5 * dt * k1v), v + 0.5 * dt * k1v
        k3v, k3z = acc(v + 0.5 * dt * k2v), v + 0.5 * dt * k2v
        k4v, k4z = acc(v + dt * k3v), v + dt * k3v
        v1 = v + dt / 6.0 * (k1v + 2 * k2v + 2 * k3v + k4v)
        z1 = z + dt / 6.0 * (k1z + 2 * k2z + 2 * k3z + k4z)
        a1 = acc(v1)
        if v1 >= target:
            # cubic Hermite of v on [t, t + dt] from (v, a0), (v1, a1); bisect for the crossing
            def vh(s: float) -> float:
                h00, h10, h01, h11 = 2 * s**3 - 3 * s**2 + 1, s**3 - 2 * s**2 + s, -2 * s**3 + 3 * s**2, s**3 - s**2
                return h00 * v + h10 * dt * a0 + h01 * v1 + h11 * dt * a1

            lo_s, hi_s = 0.0, 1.0
            for _ in range(60):
                mid = 0.5 * (lo_s + hi_s)
                if vh(mid) < target:
                    lo_s = mid
                else:
                    hi_s = mid
            s = 0.5 * (lo_s + hi_s)
            # z = ∫ v: integrate the Hermite interpolant of v from 0 to s exactly
            zc = z + dt * (v * (s**4 / 2 - s**3 + s) + dt * a0 * (s**4 / 4 - 2 * s**3 / 3 + s**2 / 2)
                           + v1 * (-s**4 / 2 + s**3) + dt * a1 * (s**4 / 4 - s**3 / 3))
            ts.append(t + s * dt)
            vs.append(target)
            zs.append(zc)
            return SettlingResult(v_s, t + s * dt, zc, fraction, ts, vs, zs)
        t, v, z, a0 = t + dt, v1, z1, a1
        ts.append(t)
        vs.append(v)
        zs.append(z)
        if t > 1e4 * tau:
            break
    raise RuntimeError(f"settle: {law!r} did not reach {fraction} v_s (a jump of the law may trap it)")
