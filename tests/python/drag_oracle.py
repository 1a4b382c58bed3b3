"""An independent Python implementation of the engine's drag laws: the test oracle.

Written from the equations (docs/theory/drag.md and the model pages docs/models/drag/*.md), apart from the
engine's kernels in ``src/grainflow/coupling/drag/*_kernel.hpp``, so that each side is checked against the
other (``test_settling_ode.py``) and against the published tables. It lives in the tests, not in the package:
the package has one implementation of every law, the engine's.
"""

from __future__ import annotations

import math

_KH_SMALL = 1e-15  # φ floor (OpenFOAM SMALL), docs/theory/drag.md §5.7 (b)


def _clamp(a: float, lo: float) -> float:
    return min(1.0, max(lo, a))


def _sn_cdre24(re: float) -> float:
    # Schiller–Naumann c_D Re/24 with CFDEMcoupling's cap c_D = max(0.44, SN), docs/theory/drag.md §5.2, Eq. 2.5.
    return max(1.0 + 0.15 * re**0.687, 0.44 * re / 24.0)


def _wen_yu(d: float, w: float, a: float, rho: float, mu: float, cap: bool) -> float:
    re = a * rho * d * w / mu  # Re_{p,α}, docs/theory/drag.md §5.5
    cdre24 = 0.44 * re / 24.0 if (cap and re > 1000.0) else 1.0 + 0.15 * re**0.687
    return 3.0 * math.pi * mu * d * cdre24 * a**-2.65  # K^A = (π/8) c_D ρ d² |w| α^-1.65, docs/theory/drag.md §5.5


def _ergun(d: float, w: float, a: float, rho: float, mu: float) -> float:
    vp = math.pi * d**3 / 6.0
    return vp * (150.0 * (1.0 - a) * mu / (a * d * d) + 1.75 * rho * w / d)  # docs/theory/drag.md §5.4


def _kh_f0(phi: float, c17: float) -> float:
    if phi > 0.4:
        return 10.0 * phi / (1.0 - phi) ** 3
    num = 1.0 + 3.0 * math.sqrt(0.5 * phi) + (135.0 / 64.0) * phi * math.log(phi) + c17 * phi
    return num / (1.0 + 0.681 * phi - 8.48 * phi**2 + 8.16 * phi**3)  # Eq. 2.24, docs/theory/drag.md §5.7


def _kh_f3(phi: float) -> float:
    return 0.0673 + 0.212 * phi + 0.0232 / (1.0 - phi) ** 5


def _law_alpha(law: str, alpha_f: float) -> float:
    lo = {"di_felice": 0.3, "koch_hill_cfdem": 0.4, "koch_hill_printed": 0.4, "beetstra": 0.4,
          "gidaspow": 0.1, "gidaspow_cfdem": 0.1, "ergun": 0.1, "wen_yu": 0.1}.get(law)
    return alpha_f if lo is None else _clamp(alpha_f, lo)  # docs/theory/drag.md §5.9


def oracle_K(law: str, d_p: float, w: float, *, alpha_f: float = 1.0, rho_f: float = 1000.0, mu_f: float = 1e-3,
             model: str = "A") -> float:
    """K_p [kg/s] with F_D = K_p (u − v_p), as the engine's law ``law`` (Model A, or B = K^A/α_f)."""
    a = _law_alpha(law, alpha_f)
    stokes = 3.0 * math.pi * mu_f * d_p
    if law == "stokes":
        k = stokes
    elif law == "schiller_naumann":
        k = stokes * _sn_cdre24(rho_f * d_p * w / mu_f)  # Re without α_f, docs/theory/drag.md §5.2
    elif law == "wen_yu":
        k = _wen_yu(d_p, w, a, rho_f, mu_f, True)
    elif law == "ergun":
        k = _ergun(d_p, w, a, rho_f, mu_f)
    elif law in ("gidaspow", "gidaspow_cfdem"):
        k = _ergun(d_p, w, a, rho_f, mu_f) if a <= 0.8 else _wen_yu(d_p, w, a, rho_f, mu_f, law == "gidaspow")
    elif law == "di_felice":
        re = a * rho_f * d_p * w / mu_f
        lg = math.log10(max(re, 1e-300))
        chi = 3.7 - 0.65 * math.exp(-0.5 * (1.5 - lg) ** 2)  # Eq. 2.23, docs/theory/drag.md §5.6
        s = 0.63 * math.sqrt(w) + 4.8 * math.sqrt(mu_f / (a * rho_f * d_p))  # (c_D |w|)^{1/2}
        k = math.pi / 8.0 * s * s * rho_f * d_p * d_p * a ** (2.0 - chi)
    elif law in ("koch_hill_cfdem", "koch_hill_printed"):
        phi = max(1.0 - a, _KH_SMALL)
        re = a * rho_f * d_p * w / mu_f
        if law == "koch_hill_cfdem":
            f = _kh_f0(phi, 16.14) + 0.5 * _kh_f3(phi) * re  # docs/theory/drag.md §5.7 (b)
        else:  # as printed, μ for ν (test oracle only), docs/theory/drag.md §5.7 (a)
            f0 = _kh_f0(phi, 17.14)
            f = f0 + 0.25 * (0.110 + 5.10e-4 * math.exp(11.6 * phi)) * re * re if re < 40.0 else \
                f0 + 0.5 * _kh_f3(phi) * re
        k = stokes * a * a * f
    else:  # beetstra, docs/theory/drag.md §5.8
        phi = 1.0 - a
        re = a * rho_f * d_p * w / mu_f
        e = 0.5 * (1.0 + 4.0 * phi)
        re_e = re**e
        num = (re / a + 3.0 * phi * a * re + 8.4 * re**0.657) * re_e
        f = 10.0 * phi / a**2 + a**2 * (1.0 + 1.5 * math.sqrt(phi)) + 0.413 / (24.0 * a * a) * num / (re_e + 10.0 ** (3.0 * phi))
        k = stokes * a * f
    return k / min(1.0, a) if model == "B" else k
