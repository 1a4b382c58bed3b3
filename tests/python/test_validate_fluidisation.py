"""``grainflow validate fluidisation``: a liquid-fluidised bed of 3 mm glass in water (docs/fluidisation.md).

The default tier runs the quick study once (400 spheres, U = 0.5, 2.4, 3.2 U_mf of Wen–Yu, Gidaspow drag, whose
dense branch is Ergun itself; ~2 min on one core) and checks the physics that must hold even there: the
fixed-bed pressure gradient against Ergun at the measured porosity, the fluidised-bed pressure drop against the
buoyant bed weight, and a bed that expands monotonically with U. The slow tier runs the full sweep (2000 spheres,
8 velocities, Di Felice) and checks that the reported-not-gated numbers (U_mf, the plateau, the Richardson–Zaki
exponent) are produced and lie in a physically sane range.
"""

from __future__ import annotations

import csv
import math

import pytest

from grainflow.cli import main
from grainflow.analysis.settling_ode import terminal_velocity
from grainflow.validate import fluidisation as F


def _rows(path):
    with open(path, newline="") as f:
        return list(csv.DictReader(f))


def test_reference_formulas():
    """The correlations against values worked by hand from the published forms (docs/fluidisation.md §2)."""
    # Ar = 1000 * 1500 * 9.81 * (3e-3)^3 / (1e-3)^2 = 397 305; Re_mf = sqrt(33.7^2 + 0.0408 Ar) - 33.7 = 97.95
    assert F.archimedes() == pytest.approx(397305.0, rel=1e-6)
    assert F.wen_yu_umf() == pytest.approx((math.sqrt(33.7**2 + 0.0408 * 397305.0) - 33.7) * 1e-6 / 3e-3, rel=1e-9)
    assert F.wen_yu_umf() == pytest.approx(0.03266, abs=1e-5)
    # Ergun's U_mf balances the buoyant weight per bed volume (1 - eps)(rho_p - rho_f) g
    for eps in (0.38, 0.42, 0.46):
        u = F.ergun_umf(eps)
        assert F.ergun_gradient(u, eps) == pytest.approx((1 - eps) * 1500.0 * 9.81, rel=1e-12)
    # Exponents: RZ 4.45 Re^-0.1 at Re = 100 -> 2.808; 2.39 above 500; Rowe 4.7 -> 0.41/0.175 = 2.343 and
    # Garside & Al-Dibouni 5.1 -> 2.7 at the two ends
    assert F.rz_exponent(100.0) == pytest.approx(4.45 * 100.0**-0.1, rel=1e-12)
    assert F.rz_exponent(1e3) == 2.39 and F.rz_exponent(0.1) == 4.65
    assert F.rz_exponent(1e-8, "rowe") == pytest.approx(4.7, abs=1e-4)
    assert F.rz_exponent(1e12, "rowe") == pytest.approx(0.41 / 0.175, rel=1e-3)
    assert F.rz_exponent(1e-8, "garside_al_dibouni") == pytest.approx(5.1, abs=1e-4)
    assert F.rz_exponent(1e12, "garside_al_dibouni") == pytest.approx(2.7, rel=1e-3)
    # A homogeneous bed at alpha_f -> 1 is an isolated sphere: the law's U(alpha_f = 1) is its terminal velocity
    for law in ("di_felice", "gidaspow"):
        v_t = terminal_velocity(law, F.D_P, rho_p=F.RHO_P, rho_f=F.RHO_F, nu_f=F.NU_F, g=F.G)
        assert F.law_superficial_velocity(law, 1.0) == pytest.approx(v_t, rel=1e-6)
    # and below alpha_f = 0.8 Gidaspow is Ergun: its U_mf at the packing is Ergun's
    assert F.law_superficial_velocity("gidaspow", 0.42) == pytest.approx(F.ergun_umf(0.42), rel=1e-6)


@pytest.fixture(scope="module")
def quick(tmp_path_factory):
    out = tmp_path_factory.mktemp("fluidisation_quick")
    res = F.run_study(F.QUICK, ("gidaspow",), out, quick=True, log=lambda s: None)
    return res, _rows(res["csv"])


def test_quick_table_and_plots(quick):
    res, rows = quick
    assert len(rows) == len(F.QUICK.U_over_umf) and tuple(rows[0]) == F.COLUMNS
    for p in res["plots"]:
        assert p.stat().st_size > 10_000
    assert "Richardson–Zaki" in res["summary"].read_text()
    assert res["bed"]["settled"] and res["bed"]["n_particles"] == F.QUICK.n_particles
    assert 0.36 < res["bed"]["alpha_f0"] < 0.46  # a random packing of equal spheres sedimented in water


def test_quick_fixed_bed_against_ergun(quick):
    """U = 0.5 U_mf: the bed stays packed, and the interior pressure gradient is Ergun's at the interior α_f.

    Tolerance 12 %: the law is Ergun at each sphere's interpolated α_f, but with 9 mm lateral cells (3 d) the
    flow takes the more open cell columns of the random packing, which lowers the pressure drop, as the dense-bed
    test shows for a frozen bed (tests/cpp/coupling/test_dense_bed.cpp: −1.8 % at 10 mm, −4.5 % at 6 mm cells,
    with the divided void fraction); the trilinear void fraction and a bed of only 10 d add the smearing of the
    two bed faces into the three interior layers. Measured −7.9 %. The whole-bed ΔP/H is reported only
    (measured −29 %: the spheres of the bottom and top layers see an α_f diluted by the empty cells)."""
    _, rows = quick
    r = rows[0]
    assert r["steady"] == "True"
    assert float(r["H_over_H0"]) < 1.01 and float(r["dP_over_W"]) < 0.85
    assert float(r["dpdz_interior"]) / float(r["ergun_dpdz_interior"]) == pytest.approx(1.0, abs=0.12)
    # the drag law in this bed is Ergun (Gidaspow below α_f = 0.8), so the law's gradient is Ergun's
    assert float(r["law_dpdz_interior"]) == pytest.approx(float(r["ergun_dpdz_interior"]), rel=1e-9)


def test_quick_fluidised_plateau_is_the_buoyant_weight(quick):
    """U = 2.4 and 3.2 U_mf: ΔP = N (ρ_p − ρ_f) V_p g / A, from the column's momentum balance with the modified
    pressure (the fluid's own weight removed) once no sphere rests on the floor and the accelerations average
    out. Upper bound +2 %: the sampled window's mean (sample scatter 1.4 % of W, some 15 samples);
    lower bound −6 %: the spheres of the bottom layer see an α_f diluted by the empty inlet cells (trilinear
    deposition), feel less drag and partly rest on the floor, which then carries a part of the weight (measured
    −4.2 % at 2.4 U_mf, −0.6 % at 3.2 U_mf; the floor's share is checked by the momentum balance below)."""
    _, rows = quick
    for r in rows[1:]:
        assert 0.94 <= float(r["dP_over_W"]) <= 1.02, r
        assert r["lid_contact"] == "False"


def test_quick_column_momentum_balance(quick):
    """ΔP A + F_floor = N (ρ_p − ρ_f) V_p g for every run: what the pressure drop does not carry, the floor does
    (F_floor = weight minus the fluid force on the spheres). Exact for a steady packed bed (measured 1.5e-5); the
    fluidised beds' time averages over some 15 samples carry the fluctuations of ΔP and of the particle momentum
    (sample scatter of ΔP 1.4–2.5 % of W, of the momentum similar): tolerance 2 %."""
    _, rows = quick
    assert float(rows[0]["dP_over_W"]) + float(rows[0]["support_over_W"]) == pytest.approx(1.0, abs=1e-3)
    for r in rows[1:]:
        assert float(r["dP_over_W"]) + float(r["support_over_W"]) == pytest.approx(1.0, abs=0.02), r


def test_quick_bed_expands_monotonically(quick):
    _, rows = quick
    H = [float(r["H"]) for r in rows]
    a = [float(r["alpha_f_bed"]) for r in rows]
    assert H == sorted(H) and a == sorted(a)
    assert float(rows[1]["H_over_H0"]) > 1.2 and float(rows[2]["H_over_H0"]) > float(rows[1]["H_over_H0"]) + 0.1


@pytest.mark.parametrize("argv, words", [
    (["--drags", "stokes"], ["--drags", "'stokes'", "allowed", "di_felice"]),
    (["--quick", "--full"], ["--quick", "--full", "not both"]),
    (["--legacy"], ["--legacy", "validate settling only"]),
    (["--models", "B"], ["--models", "'B'", "Model A"]),
    (["--void-fraction", "divided"], ["--void-fraction", "'divided'", "trilinear"]),
])
def test_cli_bad_options(tmp_path, capsys, argv, words):
    assert main(["validate", "fluidisation", "--out", str(tmp_path)] + argv) == 2
    err = capsys.readouterr().err
    for w in words:
        assert w in err, err


@pytest.mark.slow
def test_full_sweep_reports_sane_numbers(tmp_path):
    """The full sweep (2000 spheres, 8 velocities, Di Felice; 34 min wall on one niced core of the loaded machine):
    the numbers the study reports without a gate exist and are physically sane (ranges, not tolerances: U_mf
    within a factor 2 of Wen–Yu, the plateau within 10 % of the buoyant weight, n between the creeping-flow and
    Newton limits 2.3–5.1). Measured 2026-12-15: U_mf 38.8 mm/s, plateau 0.975 W/A, n 2.46 (docs/fluidisation.md)."""
    res = F.run_study(F.FULL, ("di_felice",), tmp_path, log=lambda s: None)
    rows = _rows(res["csv"])
    assert len(rows) == len(F.FULL.U_over_umf)
    u, f = res["umf"]["di_felice"], res["rz"]["di_felice"]
    assert u["n_fixed"] >= 2 and u["n_fluidised"] >= 3
    assert 0.5 < u["umf_measured"] / F.wen_yu_umf() < 2.0
    assert 0.9 < u["plateau_over_W"] < 1.1
    assert 2.3 < f["n_fit"] < 5.1 and f["n_points"] >= 3
    H = [float(r["H"]) for r in rows]
    assert H == sorted(H)
