"""Literature scaling laws of the planar column collapse (docs/collapse.md §7, Table 6.1).

Run-out Δl/l₀ = (l∞ − l₀)/l₀ and final height h∞/l₀ as functions of the aspect ratio a = H₀/l₀.

Prefactors — what is used and why (see docs/collapse.md):

* **Lajeunesse et al. (2005)** and **Lube et al. (2005)**: the coefficients printed in Table 6.1 of
  the dissertation (Lajeunesse: 1; Lube: c₁ = 1.2, 1.9, c₂ = 1.0–1.1). They reproduce the reference study's
  derived predictions (l∞ = 16.7 cm, h∞ = 7.4 cm; l∞ = 18.8 cm, h∞ = 7.7–8.4 cm for a = 1.7,
  l₀ = 6.2 cm). The spec warns that secondary sources quote other prefactors (1.8/2.3 for
  Lajeunesse, 1.6/2.2 for Lube); the original papers could not be consulted here, so those sets
  are offered as ``prefactors="secondary"`` for comparison and every prediction is labelled
  "unverified against the original paper".
* **Balmforth & Kerswell (2005)** (JFM 538, 399–428): their abstract states H/h∞ ∼ a^0.6 in wide
  channels and (l∞ − L)/L ∼ a^(0.9±0.1), with material-dependent constants. Table 6.1 prints
  h∞/l₀ = c₃ a^0.6; from H/h∞ ∼ a^0.6 and H = a l₀ it follows h∞/l₀ ∼ a^0.4, so the printed
  exponent is taken to be a transcription error and 0.4 is used. Without the material constants
  the law gives exponents only: :func:`balmforth_2005` needs the constants, and
  :func:`implied_balmforth_constants` returns the constants a run implies (for comparing runs).
"""

from __future__ import annotations

import math

__all__ = ["lajeunesse_2005", "lube_2005", "balmforth_2005", "implied_balmforth_constants", "predictions"]

_UNVERIFIED = "prefactors as printed in the dissertation's Table 6.1; unverified against the original paper"


def _check(a: float) -> float:
    a = float(a)
    if not a > 0:
        raise ValueError(f"a = {a!r}: the aspect ratio H0/l0 must be > 0 [-]")
    return a


def lajeunesse_2005(a: float, *, prefactors: str = "table_6_1") -> dict:
    """Lajeunesse, Monnier & Homsy (Phys. Fluids 17, 103302, 2005), as in Table 6.1.

    Parameters
    ----------
    a : float, -
        Aspect ratio H₀/l₀.
    prefactors : {"table_6_1", "secondary"}, optional (default is "table_6_1")
        ``table_6_1``: Δl/l₀ = a (a ≤ 3), a^(2/3) (a > 3). ``secondary``: 1.8 a and 2.3 a^(2/3), the
        coefficients the reference study quotes from secondary sources.

    Returns
    -------
    dict
        ``runout`` Δl/l₀ [-], ``height`` h∞/l₀ [-] (a for a ≤ 0.7, a^(1/3) above; no secondary
        prefactor is quoted for it), ``note``.

    Examples
    --------
    >>> p = lajeunesse_2005(1.7)
    >>> round(6.2 * (1 + p["runout"]), 1), round(6.2 * p["height"], 1)  # cm; docs/collapse.md §7: 16.7, 7.4
    (16.7, 7.4)
    """
    a = _check(a)
    c_lo, c_hi = {"table_6_1": (1.0, 1.0), "secondary": (1.8, 2.3)}[prefactors]
    runout = c_lo * a if a <= 3.0 else c_hi * a ** (2.0 / 3.0)
    height = a if a <= 0.7 else a ** (1.0 / 3.0)
    return {"runout": runout, "height": height, "note": _UNVERIFIED if prefactors == "table_6_1"
            else "secondary-source prefactors quoted by the reference study; unverified"}


def lube_2005(a: float, *, c2: float = 1.0, prefactors: str = "table_6_1") -> dict:
    """Lube, Huppert, Sparks & Freundt (Phys. Rev. E 72, 041301, 2005), as in Table 6.1.

    Parameters
    ----------
    a : float, -
    c2 : float, optional (default is 1.0; Table 6.1 gives 1.0–1.1)
        Prefactor of h∞/l₀ = c₂ a^(2/5) for a > 1.15.
    prefactors : {"table_6_1", "secondary"}, optional (default is "table_6_1")
        Run-out Δl/l₀ = c₁ a for a < 1.8 and c₁' a^(2/3) for a > 2.8 with (c₁, c₁') = (1.2, 1.9)
        (Table 6.1) or (1.6, 2.2) (secondary sources).

    Returns
    -------
    dict
        ``runout``, ``height`` [-] and ``note``; the run-out is NaN in the transition 1.8 ≤ a ≤ 2.8,
        where the paper gives no law.

    Examples
    --------
    >>> p = lube_2005(1.7)
    >>> round(6.2 * (1 + p["runout"]), 1), round(6.2 * p["height"], 1)  # cm; docs/collapse.md §7: 18.8, 7.7
    (18.8, 7.7)
    """
    a = _check(a)
    c1, c1p = {"table_6_1": (1.2, 1.9), "secondary": (1.6, 2.2)}[prefactors]
    if a < 1.8:
        runout = c1 * a
    elif a > 2.8:
        runout = c1p * a ** (2.0 / 3.0)
    else:
        runout = float("nan")
    height = a if a <= 1.15 else c2 * a ** 0.4
    return {"runout": runout, "height": height, "note": _UNVERIFIED if prefactors == "table_6_1"
            else "secondary-source prefactors quoted by the reference study; unverified"}


def balmforth_2005(a: float, *, c_runout: float, c_height: float, exponent_runout: float = 0.9) -> dict:
    """Balmforth & Kerswell (JFM 538, 399–428, 2005), wide channels.

    Δl/l₀ = c_runout a^0.9 and h∞/l₀ = c_height a^0.4 (from H/h∞ ∼ a^0.6; Table 6.1 prints a^0.6
    for h∞/l₀, read here as a transcription error). The constants are material dependent and not
    given in the paper's abstract, so they must be supplied.
    """
    a = _check(a)
    return {"runout": c_runout * a**exponent_runout, "height": c_height * a**0.4,
            "note": "material constants supplied by the caller"}


def implied_balmforth_constants(a: float, runout: float, height: float) -> dict:
    """Constants c_runout, c_height that a measured Δl/l₀ and h∞/l₀ imply under Balmforth's exponents."""
    a = _check(a)
    return {"c_runout": runout / a**0.9, "c_height": height / a**0.4}


def predictions(a: float, l0: float) -> list[dict]:
    """Predicted final length l∞ = l₀ (1 + Δl/l₀) and height h∞ [m] of every law with a prediction.

    Parameters
    ----------
    a : float, -
        Aspect ratio.
    l0 : float, m
        Initial column length X₀.

    Returns
    -------
    list of dict
        ``law``, ``l_inf`` [m], ``h_inf`` [m], ``note``.
    """
    out = []
    for law, p in (("Lajeunesse 2005 (Table 6.1)", lajeunesse_2005(a)),
                   ("Lajeunesse 2005 (secondary prefactors)", lajeunesse_2005(a, prefactors="secondary")),
                   ("Lube 2005 (Table 6.1, c2 = 1.0)", lube_2005(a, c2=1.0)),
                   ("Lube 2005 (Table 6.1, c2 = 1.1)", lube_2005(a, c2=1.1)),
                   ("Lube 2005 (secondary prefactors)", lube_2005(a, prefactors="secondary"))):
        out.append({"law": law, "l_inf": l0 * (1.0 + p["runout"]) if not math.isnan(p["runout"]) else float("nan"),
                    "h_inf": l0 * p["height"], "note": p["note"]})
    return out
