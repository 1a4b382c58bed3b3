"""Reference settling-velocity formulas of the single-sphere benchmark (docs/settling.md §6), SI units.

All take the diameter d [m] and return v_s [m/s]; ``rho_p``, ``rho_f`` [kg/m^3], ``nu`` [m^2/s], ``g`` [m/s^2]
default to glass in water. Δ = (ρ_p − ρ_f)/ρ_f, D* = (Δ g/ν²)^{1/3} d (docs/settling.md §6).
"""

from __future__ import annotations

import math

__all__ = ["stokes", "gibbs", "zanke_printed", "zanke_natural", "soulsby", "dietrich_sphere", "REFERENCES"]

_DEF = {"rho_p": 2500.0, "rho_f": 1000.0, "nu": 1e-6, "g": 9.81}


def _delta(rho_p, rho_f):
    return (rho_p - rho_f) / rho_f


def _dstar(d, rho_p, rho_f, nu, g):
    return (_delta(rho_p, rho_f) * g / nu**2) ** (1.0 / 3.0) * d


def stokes(d, rho_p=2500.0, rho_f=1000.0, nu=1e-6, g=9.81):
    """Eq. 5.4: v_s = g Δ d²/(18 ν) (valid for Re_p ≲ 1)."""
    return g * _delta(rho_p, rho_f) * d * d / (18.0 * nu)


def gibbs(d, rho_p=2500.0, rho_f=1000.0, nu=1e-6, g=9.81):
    """Gibbs, Matthews & Link (1971), Eq. 5.5 in its SI form (§8.3; the printed coefficients are CGS)."""
    D = _delta(rho_p, rho_f)
    return 10.0 * (math.sqrt(900.0 * nu**2 + g * d * d * D * (3.869e-3 + 2.4801 * d)) - 30.0 * nu) / (
        0.011607 + 7.4405 * d)


def zanke_printed(d, rho_p=2500.0, rho_f=1000.0, nu=1e-6, g=9.81):
    """Zanke as printed (Eq. 5.6, §8.4): v_s = (30 ν/d)[√(1 + (0.155 D*)³) − 1]."""
    ds = _dstar(d, rho_p, rho_f, nu, g)
    return 30.0 * nu / d * (math.sqrt(1.0 + (0.155 * ds) ** 3) - 1.0)


def zanke_natural(d, rho_p=2500.0, rho_f=1000.0, nu=1e-6, g=9.81):
    """Widely cited Zanke (1977) natural-sand form (docs/settling.md §6): v_s = (10 ν/d)[√(1 + 0.01 D*³) − 1]."""
    ds = _dstar(d, rho_p, rho_f, nu, g)
    return 10.0 * nu / d * (math.sqrt(1.0 + 0.01 * ds**3) - 1.0)


def soulsby(d, rho_p=2500.0, rho_f=1000.0, nu=1e-6, g=9.81):
    """Soulsby (1997), Eq. 5.7 (natural sand): v_s = (ν/d)[(10.36² + 1.049 D*³)^{1/2} − 10.36]."""
    ds = _dstar(d, rho_p, rho_f, nu, g)
    return nu / d * (math.sqrt(10.36**2 + 1.049 * ds**3) - 10.36)


def dietrich_sphere(d, rho_p=2500.0, rho_f=1000.0, nu=1e-6, g=9.81):
    """Dietrich (1982), Eq. 5.8 for spheres (CSF = 1, P = 6: R2 = 0, R3 = 1): v_s = (Δ g ν 10^{R1})^{1/3},
    R1 in X = lg D* as printed (docs/settling.md §6)."""
    X = math.log10(_dstar(d, rho_p, rho_f, nu, g))
    R1 = -3.76715 + 5.78832 * X - 0.88335 * X**2 - 0.15525 * X**3 + 0.04536 * X**4
    return (_delta(rho_p, rho_f) * g * nu * 10.0**R1) ** (1.0 / 3.0)


REFERENCES = {"Stokes": stokes, "Gibbs": gibbs, "Zanke (printed)": zanke_printed, "Soulsby": soulsby,
              "Dietrich (sphere)": dietrich_sphere}
