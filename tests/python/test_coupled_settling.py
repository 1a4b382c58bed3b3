"""Coupled CFD-DEM from a case file: one 3 mm glass sphere settling in water (cases/settling_3mm, spec
docs/settling.md §7 test 3, physical configuration with buoyancy).

Reference: the isolated-sphere terminal velocity of the case's drag law (Di Felice) at α_f = 1 in fluid at rest,
solved independently by grainflow.analysis.settling_ode (bisection on K_p(w) w = (ρ_p − ρ_f) V_p g; docs/settling.md §6 table H1:
0.3079 m/s).

Tolerance of the terminal velocity, 2 % (tighter than the reference study's 5 % target, which covers all IPs and void-fraction
models):
* box wall effect: an unresolved model (cells of 2 d_p) does not resolve the sphere's boundary layer, so the walls
  act only through the return flow of the displaced volume, V_p v_s / A_box = 3e-6 m/s (1e-5 of v_s), and through
  the confinement of the self-induced wake in a box 11.9 d_p wide (measured here: well below 1 %);
* coupling: the sphere's own disturbance of the fluid in its host cells (self-induced velocity u ≈ 0.3 % of v_s
  at V_cell/V_p = 15) and α_f ≈ 0.99 interpolated at the particle, which raises the Di Felice drag by
  α_f^(1−χ) ≈ 3 %; the two partly cancel (measured: −0.8 %).
A missing buoyancy (docs/settling-legacy.md §1) would give the H2 value 0.4083 m/s, +33 %, and fail here.
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest

from grainflow.case import load_case
from grainflow.analysis.settling_ode import settle, terminal_velocity

ROOT = Path(__file__).resolve().parents[2]
CASE = ROOT / "cases" / "settling_3mm" / "case.toml"
D_P, RHO_P, RHO_F, G = 3e-3, 2500.0, 1000.0, 9.81
Z_STOP = 0.03  # [m] end of the measuring window: 5 d_p, at least 3 cm above the floor (docs/settling.md §5)


def _record(sim, t_end: float) -> np.ndarray:
    """(t, z, v_z, F_z, α_f at the particle) at the end of every coupling interval until z < Z_STOP."""
    q = sim.step_quantum
    rows = []
    while sim.time < t_end:
        sim.advance(steps=q)
        x, v, f = (np.asarray(getattr(sim.particles, n))[0] for n in ("x", "v", "f_ext"))
        rows.append((sim.time, x[2], v[2], f[2], sim.engine.fluid_at_particles()["alpha_f"][0]))
        if x[2] < Z_STOP:
            break
    return np.array(rows)


@pytest.fixture(scope="module")
def trace(tmp_path_factory):
    from grainflow.simulation import Simulation

    case = load_case(CASE)
    sim = Simulation(case, out=tmp_path_factory.mktemp("settling"))
    sim.engine.setup()
    z0 = float(np.asarray(sim.particles.x)[0, 2])
    return z0, _record(sim, float(case["simulation"]["end_time"]))


def test_sphere_reaches_isolated_terminal_velocity(trace):
    z0, r = trace
    assert r[-1, 1] < Z_STOP, "the case's end_time is too short to reach the end of the measuring window"
    # Window (docs/settling.md §5): the last 40 % of the fall, ending Z_STOP above the floor.
    z_hi = Z_STOP + 0.4 * (z0 - Z_STOP)
    w = (r[:, 1] <= z_hi) & (r[:, 1] >= Z_STOP)
    assert w.sum() > 100
    v = -r[w, 2]
    v_s = v.mean()
    first, second = np.array_split(v, 2)
    # Terminal (docs/settling.md §5): |v| changes by less than 0.5 % across the window.
    assert abs(second.mean() - first.mean()) < 0.005 * v_s
    v_ref = terminal_velocity("di_felice", D_P, rho_p=RHO_P, rho_f=RHO_F, nu_f=1e-6, g=G, buoyancy=True)
    assert v_ref == pytest.approx(0.3079, abs=5e-5)  # docs/settling.md §6 H1 table
    err = v_s / v_ref - 1.0
    print(f"settling_3mm: v_s = {v_s:.5f} m/s, isolated Di Felice {v_ref:.5f} m/s, error {100 * err:+.2f} %")
    assert abs(err) < 0.02
    # At terminal velocity the whole fluid force (drag + buoyancy + ∇p + viscous) carries the weight ρ_p V_p g;
    # 0.5 %: the plateau criterion above.
    weight = RHO_P * math.pi * D_P**3 / 6.0 * G
    assert r[w, 3].mean() == pytest.approx(weight, rel=0.005)
    # The sphere stays on its axis (symmetric start at a vertex line of four cells).
    assert np.all(r[w, 4] > 0.95)


def _distance_to_fraction(z0: float, r: np.ndarray, v_target: float) -> float:
    """Distance fallen when the settling speed first reaches v_target (linear in v between interval ends)."""
    v = -r[:, 2]
    k = int(np.argmax(v >= v_target))
    assert v[k] >= v_target > 0.0 and k > 10, "the trace does not resolve the acceleration phase"
    s = (v_target - v[k - 1]) / (v[k] - v[k - 1])
    return z0 - (r[k - 1, 1] + s * (r[k, 1] - r[k - 1, 1]))


def test_acceleration_distance_matches_the_ode(trace):
    """Transient: the distance to reach 95 % of v_s matches the single-particle ODE within 5 %.

    ODE: grainflow.analysis.settling_ode.settle, the same Di Felice law at α_f = 1 in fluid at rest, RK4, no Basset force.
    The run has no virtual mass, so it is compared with the ODE at c_VM = 0 (the virtual-mass run is the next test); the ODE at c_VM = 0.5 (+20 % inertia for glass in water) is ≈ 20 %
    longer and must be clearly farther away. Each side uses its own terminal velocity (the run's plateau, which
    is 0.8 % below the isolated value), so the comparison is of the transient's shape; the 95 % crossing is
    interpolated between interval ends (Δt_c = 5e-4 s, < 0.2 mm of fall at v_s). Tolerance 5 % (the target): the
    self-induced disturbance and α_f ≈ 0.99 at the particle change the drag by ≈ 1–3 % along the path.
    """
    z0, r = trace
    z_hi = Z_STOP + 0.4 * (z0 - Z_STOP)
    w = (r[:, 1] <= z_hi) & (r[:, 1] >= Z_STOP)
    v_s = -r[w, 2].mean()
    z_run = _distance_to_fraction(z0, r, 0.95 * v_s)
    ode = settle("di_felice", D_P, rho_p=RHO_P, rho_f=RHO_F, nu_f=1e-6, g=G, c_vm=0.0, buoyancy=True)
    ode_vm = settle("di_felice", D_P, rho_p=RHO_P, rho_f=RHO_F, nu_f=1e-6, g=G, c_vm=0.5, buoyancy=True)
    err = z_run / ode.z_frac - 1.0
    print(f"settling_3mm: distance to 95 % v_s {1e3 * z_run:.2f} mm, ODE {1e3 * ode.z_frac:.2f} mm ({100 * err:+.2f} %),"
          f" ODE with virtual mass {1e3 * ode_vm.z_frac:.2f} mm")
    assert abs(err) < 0.05
    assert abs(z_run / ode_vm.z_frac - 1.0) > 0.10


def _virtual_mass_case(folder):
    """The settling_3mm case with "virtual_mass" in the force list (c_VM = 0.5)."""
    text = CASE.read_text().replace("buoyancy = true\n", 'buoyancy = true\nforces = ["drag", "pressure_gradient", '
                                    '"viscous", "buoyancy", "virtual_mass"]\nvirtual_mass_coefficient = 0.5\n', 1)
    assert "virtual_mass" in text
    (folder / "case.toml").write_text(text)
    (folder / "sphere.csv").write_text((CASE.parent / "sphere.csv").read_text())
    return load_case(folder / "case.toml")


def test_acceleration_distance_with_virtual_mass(trace, tmp_path):
    """Transient with virtual mass (docs/settling-legacy.md §6, docs/settling.md §7 test 4): the same case with
    "virtual_mass" in the force list (c_VM = 0.5: the DEM integrates with m_p + c_VM ρ_f V_p, the coupler adds the
    explicit c_VM ρ_f V_p Du/Dt) reaches 95 % of v_s at the distance of the ODE with c_vm = 0.5 within 5 %.

    v_s: the plateau of the run without virtual mass (the added mass does not change the terminal velocity, and
    this run stops after 1.3 × the ODE distance to stay short). Tolerance 5 % as above; the ODE without virtual
    mass is ≈ 20 % shorter and must be farther.
    """
    from grainflow.simulation import Simulation

    z0, r0 = trace
    z_hi = Z_STOP + 0.4 * (z0 - Z_STOP)
    w = (r0[:, 1] <= z_hi) & (r0[:, 1] >= Z_STOP)
    v_s = -r0[w, 2].mean()
    ode_vm = settle("di_felice", D_P, rho_p=RHO_P, rho_f=RHO_F, nu_f=1e-6, g=G, c_vm=0.5, buoyancy=True)
    ode = settle("di_felice", D_P, rho_p=RHO_P, rho_f=RHO_F, nu_f=1e-6, g=G, c_vm=0.0, buoyancy=True)
    case = _virtual_mass_case(tmp_path)
    sim = Simulation(case, out=tmp_path / "out")
    sim.engine.setup()
    q = sim.step_quantum
    rows = []
    while True:
        sim.advance(steps=q)
        x, v = (np.asarray(getattr(sim.particles, n))[0] for n in ("x", "v"))
        rows.append((sim.time, x[2], v[2]))
        if z0 - x[2] > 1.3 * ode_vm.z_frac:
            break
    z_run = _distance_to_fraction(z0, np.array(rows), 0.95 * v_s)
    err = z_run / ode_vm.z_frac - 1.0
    print(f"settling_3mm + virtual mass: distance to 95 % v_s {1e3 * z_run:.2f} mm, ODE (c_VM = 0.5) "
          f"{1e3 * ode_vm.z_frac:.2f} mm ({100 * err:+.2f} %), ODE without {1e3 * ode.z_frac:.2f} mm")
    assert abs(err) < 0.05
    assert abs(z_run / ode.z_frac - 1.0) > 0.10


@pytest.mark.parametrize("virtual_mass", [False, True])
def test_coupled_restart_is_bit_for_bit(tmp_path, engine, virtual_mass):
    """Restart continues bit for bit; with virtual mass too (the checkpoint holds the last interval's fluid
    velocity for Du/Dt and each particle's velocity at the interval start for the added mass's reaction)."""
    from grainflow.simulation import Simulation

    case = _virtual_mass_case(tmp_path) if virtual_mass else load_case(CASE)
    a = Simulation(case, out=tmp_path / "a")
    a.engine.setup()
    q = a.step_quantum
    a.advance(steps=40 * q)
    a.write_checkpoint(tmp_path / "chk")
    a.advance(steps=40 * q)
    b = Simulation(case, out=tmp_path / "b")
    b.read_checkpoint(tmp_path / "chk")
    assert b.step == 40 * q
    b.advance(steps=40 * q)
    assert b.step == a.step
    for name in ("x", "v", "omega", "f_ext"):
        np.testing.assert_array_equal(np.asarray(getattr(a.particles, name)), np.asarray(getattr(b.particles, name)))
    fa, fb = a.engine.fluid_at_particles(), b.engine.fluid_at_particles()
    assert fa["alpha_f"] == fb["alpha_f"] and fa["u"] == fb["u"]


def test_coupled_advance_rounds_up_to_whole_intervals(tmp_path):
    from grainflow.simulation import Simulation

    sim = Simulation(load_case(CASE), out=tmp_path)
    sim.engine.setup()
    assert sim.step_quantum == 50
    sim.advance(steps=1)
    assert sim.step == 50


def test_fluid_output_series(tmp_path):
    from grainflow.simulation import Simulation

    sim = Simulation(load_case(CASE), out=tmp_path)
    sim.engine.setup()
    sim.advance(steps=100)
    master = sim.engine.write_fluid(str(tmp_path), "fluid", 0)
    sim.advance(steps=100)
    sim.engine.write_fluid(str(tmp_path), "fluid", 1)
    assert Path(master).name == "fluid_000000.pvtr"
    text = Path(master).read_text()
    for name in ("alpha_f", "U", "p", "K_pf"):
        assert f'Name="{name}"' in text
    pvd = (tmp_path / "fluid.pvd").read_text()
    assert pvd.count("<DataSet") == 2 and "fluid_000001.pvtr" in pvd
    # Read back (grainflow.analysis.fluid_io): the solid volume Σ (1 − α_f) V_cell over the pieces is the sphere's
    # (the deposition conserves it exactly, no clipping here; 1e-12: the fixed-point deposit and the sum).
    from grainflow.analysis.fluid_io import read_vtr

    c = sim.case
    dom = c["domain"]
    dx = [(hi - lo) / n for lo, hi, n in zip(dom["lo"], dom["hi"], dom["cells"])]
    solid = sum(float((1.0 - read_vtr(q)["alpha_f"]).sum()) for q in tmp_path.glob("fluid_000001_b*.vtr"))
    r = float(np.asarray(sim.particles.radius)[0])
    assert solid * dx[0] * dx[1] * dx[2] == pytest.approx(4.0 / 3.0 * math.pi * r**3, rel=1e-12)
    u = read_vtr(next(tmp_path.glob("fluid_000001_b*.vtr")))["U"]
    assert u.shape[-1] == 3 and np.all(np.isfinite(u))


def test_run_writes_fluid_series_when_asked(tmp_path):
    import shutil

    from grainflow.simulation import run

    case_dir = tmp_path / "case"
    shutil.copytree(CASE.parent, case_dir)
    toml = case_dir / "case.toml"
    text = toml.read_text()
    assert "fluid = false" in text
    toml.write_text(text.replace("fluid = false", "fluid = true"))
    res = run(toml, out=tmp_path / "out", end_time=0.04, progress=False)
    assert res.steps == 4000
    pvd_f = (tmp_path / "out" / "fluid.pvd").read_text()
    pvd_p = (tmp_path / "out" / "particles.pvd").read_text()
    assert pvd_f.count("<DataSet") == pvd_p.count("<DataSet") == 3  # t = 0, 0.02, 0.04 (output.every = 0.02)
    assert res.files["fluid"] == tmp_path / "out" / "fluid.pvd"


def test_fluid_instability_keeps_last_good_state(tmp_path, engine):
    import shutil

    from grainflow.simulation import Simulation

    case_dir = tmp_path / "case"
    shutil.copytree(CASE.parent, case_dir)
    toml = case_dir / "case.toml"
    # A Courant limit (1e-6) the flow the sphere sets up exceeds within the first intervals: the fluid solver stops.
    toml.write_text(toml.read_text().replace('pressure = "modified"\n', 'pressure = "modified"\ncfl_max = 1e-7\n'
                                             'cfl_stop = 1e-6\n'))
    sim = Simulation(load_case(toml), out=tmp_path / "out")
    sim.engine.setup()
    sim.engine.set_health_every(500)
    with pytest.raises(engine.InstabilityError, match="last good state"):
        sim.advance(steps=20000)
    base = tmp_path / "out" / "last_good"
    assert (tmp_path / "out" / "last_good.gfc").exists()
    again = Simulation(load_case(toml), out=tmp_path / "again")
    again.read_checkpoint(base)  # the saved state holds the fluid and reads back
    assert again.step % 500 == 0 and again.step < sim.step
