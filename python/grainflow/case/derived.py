"""Derived quantities of a case: DEM time-step criteria and grid geometry.

The formulas are the standard forms of docs/theory/integration.md §2.4 (not the printed
dissertation forms, which are errata there).
"""

from __future__ import annotations

import math

import numpy as np

__all__ = ["rayleigh_time", "hertz_time", "effective_modulus", "face_coordinates", "sphere_volume"]


def sphere_volume(r: float) -> float:
    """Volume of a sphere.

    Parameters
    ----------
    r : float, m
        Radius.

    Returns
    -------
    float, m^3
    """
    return 4.0 / 3.0 * math.pi * r**3


def rayleigh_time(r: float, rho: float, E: float, nu: float) -> float:
    """Rayleigh time step of a sphere.

    Parameters
    ----------
    r : float, m
        Particle radius.
    rho : float, kg/m^3
        Particle density.
    E : float, Pa
        Young's modulus.
    nu : float, -
        Poisson ratio.

    Returns
    -------
    float, s
        ``Δt_R = π r √(ρ/G) / (0.1631 ν + 0.8766)`` with ``G = E / (2(1 + ν))``.

    Notes
    -----
    Li, Xu & Thornton (2005); docs/theory/integration.md §2.4, Eq. 4.6 in its standard form.

    Examples
    --------
    >>> round(rayleigh_time(1.5e-3, 2500.0, 2149.4e6, 0.3), 8)  # 3 mm glass, spec table
    8.85e-06
    """
    G = E / (2.0 * (1.0 + nu))
    return math.pi * r * math.sqrt(rho / G) / (0.1631 * nu + 0.8766)  # Eq. 4.6 (standard); docs/theory/integration.md §2.4


def effective_modulus(E_i: float, nu_i: float, E_j: float, nu_j: float) -> float:
    """Effective Young's modulus ``1/E* = (1 − ν_i²)/E_i + (1 − ν_j²)/E_j`` [Pa] (docs/theory/contact.md §1.1)."""
    return 1.0 / ((1.0 - nu_i**2) / E_i + (1.0 - nu_j**2) / E_j)


def hertz_time(m_eff: float, R_eff: float, E_eff: float, v: float) -> float:
    """Duration of an elastic Hertz impact.

    Parameters
    ----------
    m_eff : float, kg
        Effective mass m*.
    R_eff : float, m
        Effective radius R*.
    E_eff : float, Pa
        Effective modulus E*.
    v : float, m/s
        Normal impact speed.

    Returns
    -------
    float, s
        ``t_H = 2.87 (m*² / (R* E*² v))^(1/5)`` (docs/theory/integration.md §2.4, Eq. 4.7 standard form).
    """
    return 2.87 * (m_eff**2 / (R_eff * E_eff**2 * v)) ** 0.2  # Eq. 4.7 (standard); docs/theory/integration.md §2.4


def face_coordinates(lo: float, hi: float, n: int, stretching: dict | None) -> np.ndarray:
    """Face coordinates of one grid axis.

    Parameters
    ----------
    lo, hi : float, m
        Domain bounds along the axis.
    n : int
        Number of cells.
    stretching : dict or None
        A resolved ``domain.stretching[]`` entry for this axis, or None for uniform cells.

    Returns
    -------
    ndarray (n + 1,), m
        Strictly increasing face coordinates from ``lo`` to ``hi``.
    """
    if stretching is None:
        return lo + (hi - lo) * np.arange(n + 1) / n
    if stretching["kind"] == "faces":
        return np.asarray(stretching["faces"], dtype=float)
    beta = stretching["beta"]
    s = np.arange(n + 1) / n
    L = hi - lo
    side = stretching.get("side", "both")
    if side == "both":
        x = lo + 0.5 * L * (1.0 + np.tanh(beta * (2.0 * s - 1.0)) / math.tanh(beta))
    elif side == "lo":
        x = lo + L * (1.0 + np.tanh(beta * (s - 1.0)) / math.tanh(beta))
    else:
        x = lo + L * np.tanh(beta * s) / math.tanh(beta)
    x[0], x[-1] = lo, hi  # exact end points regardless of round-off
    return x
