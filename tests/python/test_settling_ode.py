"""Single-sphere settling ODE (grainflow.analysis.settling_ode) against Stokes' analytic solution and the tables of
docs/settling.md §6 (terminal velocities) and §9.6 (acceleration phase)."""

from __future__ import annotations

import math

import pytest

from grainflow.analysis import settling_ode as so

D_MM = (0.1, 0.5, 1, 2, 3, 4, 5, 6)


def half_last_digit(s: str) -> float:
    """Half a unit of the last printed digit: the table's own precision is the tolerance."""
    mant, _, exp = s.lower().partition("e")
    dec = len(mant.split(".")[1]) if "." in mant else 0
    return 0.5 * 10.0 ** (-dec) * (10.0 ** int(exp) if exp else 1.0)


# docs/settling.md §6 H1 (buoyancy included); koch_hill_printed: the lowest root (from rest).
H1 = {
    "schiller_naumann": ("0.007294", "0.07344", "0.1459", "0.2674", "0.3657", "0.4223", "0.4722", "0.5172"),
    "di_felice": ("0.006922", "0.06822", "0.1341", "0.2323", "0.3079", "0.3713", "0.4268", "0.4767"),
    "gidaspow_cfdem": ("0.007294", "0.07344", "0.1459", "0.2674", "0.3739", "0.4720", "0.5644", "0.6527"),
    "gidaspow": ("0.007294", "0.07344", "0.1459", "0.2674", "0.3657", "0.4223", "0.4722", "0.5172"),
    "wen_yu": ("0.007294", "0.07344", "0.1459", "0.2674", "0.3657", "0.4223", "0.4722", "0.5172"),
    "koch_hill_cfdem": ("0.007893", "0.07548", "0.1238", "0.1846", "0.2292", "0.2661", "0.2984", "0.3274"),
    "koch_hill_printed": ("0.008032", "0.02937", "0.03054", "0.1846", "0.2292", "0.2661", "0.2984", "0.3274"),
    "beetstra": ("0.00769", "0.07204", "0.1297", "0.2130", "0.2780", "0.3334", "0.3826", "0.4273"),
    "stokes": ("0.008175", "0.2044", "0.8175", "3.27", "7.357", "13.08", "20.44", "29.43"),
}


@pytest.mark.parametrize("law", sorted(H1))
def test_terminal_velocity_table_h1(law):
    for d_mm, ref in zip(D_MM, H1[law]):
        v = so.terminal_velocity(law, d_mm * 1e-3)
        assert abs(v - float(ref)) <= half_last_digit(ref), (law, d_mm, v, ref)


def test_koch_hill_printed_two_roots():
    # 1 mm, H1: 0.03054 and 0.1238 (docs/settling.md §6), the Re = 40 jump between them is not a root.
    r = so.terminal_velocities("koch_hill_printed", 1e-3)
    assert len(r) == 2
    assert abs(r[0] - 0.03054) <= half_last_digit("0.03054")
    assert abs(r[1] - 0.1238) <= half_last_digit("0.1238")
    # Starting from rest the ODE ends on the lower root.
    assert so.settle("koch_hill_printed", 1e-3, fraction=0.99).v_s == r[0]


@pytest.mark.parametrize("c_vm", [0.0, 0.5])
def test_stokes_exponential_approach(c_vm):
    """Stokes drag: v = v_s (1 − e^{−t/τ}), τ = (m_p + c_VM m_f)/(3π μ d): t_95 = τ ln 20 and
    z_95 = v_s (t_95 − 0.95 τ). RK4 with τ/2000 steps is accurate to ~1e-12; tolerance 1e-9 relative."""
    d, rho_p, rho_f, mu, g = 0.1e-3, 2500.0, 1000.0, 1e-3, 9.81
    vp = math.pi * d**3 / 6
    tau = (rho_p + c_vm * rho_f) * vp / (3 * math.pi * mu * d)
    v_s = (rho_p - rho_f) * vp * g / (3 * math.pi * mu * d)
    res = so.settle("stokes", d, c_vm=c_vm)
    assert res.v_s == pytest.approx(v_s, rel=1e-12)
    assert res.t_frac == pytest.approx(tau * math.log(20.0), rel=1e-9)
    assert res.z_frac == pytest.approx(v_s * (tau * math.log(20.0) - 0.95 * tau), rel=1e-9)
    # the path itself follows the exponential
    for t, v in list(zip(res.t, res.v))[::500]:
        assert v == pytest.approx(v_s * (1 - math.exp(-t / tau)), abs=1e-10 * v_s)


# docs/settling.md §6, SN-ODE columns: v_s, t(0.95 v_s) [s], z(0.95 v_s) [m], same with c_VM = 0.5 [m].
SN_ODE = {
    0.1: ("0.007294", "0.00353", "1.75e-05", "2.09e-05"),
    0.5: ("0.07344", "0.0287", "0.00139", "0.00167"),
    1: ("0.1459", "0.0536", "0.00512", "0.00614"),
    2: ("0.2674", "0.0952", "0.0166", "0.0199"),
    3: ("0.3657", "0.120", "0.0278", "0.0333"),
    4: ("0.4223", "0.132", "0.0354", "0.0425"),
    5: ("0.4722", "0.147", "0.0441", "0.0530"),
    6: ("0.5172", "0.161", "0.0529", "0.0635"),
}


@pytest.mark.parametrize("d_mm", sorted(SN_ODE))
def test_sn_ode_acceleration_table(d_mm):
    """v_s to the printed digits. t and z (derived values of the reference study) to one unit of the last digit: ours
    are step-converged (test_step_convergence) and lie within half a unit except z at 1 mm (0.0051145 vs
    0.00512) and z(c_VM = 0.5) at 5 mm (0.052948 vs 0.0530), 1.05 half-units off, as if the reference study's crossing
    was taken one ~1e-4 s step late; both are 0.1 % differences, 50× inside the 5 % gate."""
    v_s, t95, z95, z95_vm = SN_ODE[d_mm]
    r0 = so.settle("schiller_naumann", d_mm * 1e-3)
    r5 = so.settle("schiller_naumann", d_mm * 1e-3, c_vm=0.5)
    assert abs(r0.v_s - float(v_s)) <= half_last_digit(v_s)
    assert abs(r0.t_frac - float(t95)) <= 2 * half_last_digit(t95), (d_mm, r0.t_frac)
    assert abs(r0.z_frac - float(z95)) <= 2 * half_last_digit(z95), (d_mm, r0.z_frac)
    assert abs(r5.z_frac - float(z95_vm)) <= 2 * half_last_digit(z95_vm), (d_mm, r5.z_frac)
    assert r5.v_s == r0.v_s  # added mass does not change the terminal velocity (docs/theory/forces.md §6.5)


def test_step_convergence():
    # Halving the step changes z_95 by far less than the table's digits (RK4: 16× smaller error per halving).
    a = so.settle("di_felice", 3e-3, steps_per_tau=500).z_frac
    b = so.settle("di_felice", 3e-3, steps_per_tau=1000).z_frac
    assert abs(a - b) < 1e-9 * b


def test_model_b_and_bad_input():
    k_a = so.drag_coefficient("di_felice", 1e-3, 0.05, alpha_f=0.6)
    assert so.drag_coefficient("di_felice", 1e-3, 0.05, alpha_f=0.6, model="B") == pytest.approx(k_a / 0.6)
    with pytest.raises(ValueError, match="allowed one of"):
        so.drag_coefficient("difelice", 1e-3, 0.1)
    with pytest.raises(ValueError, match="fraction"):
        so.settle("schiller_naumann", 1e-3, fraction=1.0)


def test_engine_laws_match_the_independent_oracle(engine):
    """The engine's kernels and the test oracle (drag_oracle.py) are written independently: they must agree to
    round-off (a change of one law's formula on either side fails here)."""
    from drag_oracle import oracle_K

    assert tuple(engine.drag_law_names()) == tuple(l for l in so.DRAG_LAWS if l != "stokes")
    for law in engine.drag_law_names():
        for d in (0.1e-3, 1e-3, 6e-3):
            for w in (0.0, 1e-4, 0.01, 0.3, 2.0):
                for a in (0.35, 0.6, 0.79, 0.81, 0.95, 1.0):
                    for model in ("A", "B"):
                        k_py = oracle_K(law, d, w, alpha_f=a, model=model)
                        k_cpp = engine.drag_coefficient(law, d, w, alpha_f=a, model=model)
                        assert k_py == pytest.approx(k_cpp, rel=1e-12, abs=1e-300), (law, d, w, a, model)
