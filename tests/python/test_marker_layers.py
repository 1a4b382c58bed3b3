"""Marker layers (``[[prepare]] kind = "mark"``, docs/collapse.md §4 step 8, packing C) and particle tags.

A small lattice column (5 × 2 × 12 spheres of 3 mm in contact) is marked in layers of 2 d: every particle gets
the tag 1 + floor((z − z0)/h) of its layer; with ``alternate_material`` the even layers take the marker
material (the dissertation's fast packing C), with ``alternate_diameter_increase`` they grow (its slow
packing C: 2e-7 m). Tags must reach the particle output (VTK ``tag``), ``packing.csv``, and come back through
an ``[[insert]] kind = "file"`` of that packing; an insert group's ``tag`` labels its particles.
"""

from __future__ import annotations

import csv
import math
from pathlib import Path

import numpy as np
import pytest

from grainflow.analysis.particles_io import read_frame, read_pvd
from grainflow.case import CaseError, load_case
from grainflow.simulation import Simulation, run

D = 0.003
H = 2 * D  # layer thickness

CASE = """
[simulation]
name = "marker_layers"
seed = 5
end_time = 2e-5
progress = false

[domain]
lo = [0.0, 0.0, 0.0]
hi = [0.015, 0.006, 0.05]
cells = [1, 1, 2]

[dem]
dt = 1e-6

[[materials]]
name = "glass"
density = 2500.0
youngs_modulus = 2149400000.0
poisson_ratio = 0.3

[[materials]]
name = "glass_marker"
density = 2500.0
youngs_modulus = 2149400000.0
poisson_ratio = 0.3

[[material_pairs]]
a = "glass"
b = "glass"
restitution = 0.9
friction = 0.48

[[material_pairs]]
a = "glass"
b = "glass_marker"
restitution = 0.9
friction = 0.48

[[material_pairs]]
a = "glass_marker"
b = "glass_marker"
restitution = 0.9
friction = 0.48

[[walls]]
kind = "plane"
name = "floor"
material = "glass"
point = [0.0, 0.0, 0.0]
normal = [0.0, 0.0, 1.0]

[[insert]]
kind = "lattice"
name = "column"
material = "glass"
diameter = 0.003
region = {{ lo = [0.0, 0.0, 0.0], hi = [0.015, 0.006, 0.036] }}
tag = {group_tag}

[[prepare]]
kind = "mark"
layer_thickness = {h}
{extra}
"""


def _write(tmp_path: Path, name: str, extra: str = "", group_tag: int = 0) -> Path:
    p = tmp_path / f"{name}.toml"
    p.write_text(CASE.format(h=H, extra=extra, group_tag=group_tag))
    return p


def _packing(out: Path) -> dict[str, np.ndarray]:
    with open(out / "packing.csv", newline="") as f:
        rows = list(csv.DictReader(f))
    return {k: np.array([float(r[k]) for r in rows]) for k in rows[0]}


def test_mark_tags_layers_and_alternates_the_material(tmp_path):
    res = run(_write(tmp_path, "mat", 'alternate_material = "glass_marker"', group_tag=9), out=tmp_path / "mat",
              progress=False)
    pk = _packing(res.out)
    assert len(pk["z"]) == 5 * 2 * 12
    layer = 1 + np.floor(pk["z"] / H)
    # Centres at (k + 1/2) d: two rows per layer, six layers; the group's tag 9 is overwritten by the mark.
    assert np.array_equal(pk["tag"], layer)
    assert sorted(set(pk["tag"].astype(int))) == [1, 2, 3, 4, 5, 6]
    assert np.all((pk["tag"] % 2 == 0) == (pk["type"] == 1))  # even layers: glass_marker (index 1)
    assert np.all(pk["radius"] == D / 2)
    # The VTK output carries the tags (the first frame, read back by grainflow.analysis).
    t0, path = read_pvd(res.out / "particles.pvd")[0]
    fr = read_frame(path, t0)
    assert len(fr) == 120
    assert np.array_equal(fr.tag, 1 + np.floor(fr.x[:, 2] / H))


def test_mark_grows_the_even_layers_and_the_file_insert_keeps_the_tags(tmp_path):
    inc = 2e-7  # the dissertation's slow packing C: d + 2e-4 mm in the even layers
    res = run(_write(tmp_path, "dia", f"alternate_diameter_increase = {inc}"), out=tmp_path / "dia", progress=False)
    pk = _packing(res.out)
    even = pk["tag"] % 2 == 0
    assert np.allclose(pk["radius"][even], D / 2 + inc / 2, rtol=0, atol=1e-15)
    assert np.all(pk["radius"][~even] == D / 2)
    assert np.all(pk["type"] == 0)
    # The mass follows the volume (ρ = 2500 kg/m³): checked on the live particles of a fresh preparation.
    sim = Simulation(_write(tmp_path, "dia2", f"alternate_diameter_increase = {inc}"), out=tmp_path / "dia2")
    sim.engine.setup()
    from grainflow.simulation.prepare import prepare

    prepare(sim, tmp_path / "dia2")
    r = np.asarray(sim.particles.radius)
    m = np.asarray(sim.particles.mass)
    assert np.allclose(m, 2500.0 * 4.0 / 3.0 * math.pi * r**3, rtol=1e-14, atol=0)
    # A case that inserts packing.csv gets the same tags back (the file's column wins over the group's tag).
    text = _write(tmp_path, "unused").read_text()
    text = text.split("[[insert]]")[0] + (
        '[[insert]]\nkind = "file"\nname = "packing"\nmaterial = "glass"\n'
        f'file = "{(res.out / "packing.csv").as_posix()}"\ntag = 77\n')
    again = tmp_path / "again.toml"
    again.write_text(text)
    sim2 = Simulation(again, out=tmp_path / "again")
    sim2.engine.setup()
    g = sim2.gather()
    order = np.lexsort((g["x"][:, 0], g["x"][:, 1], g["x"][:, 2]))
    assert np.array_equal(g["tag"][order], pk["tag"].astype(np.int32))


def test_insert_group_tag_and_bad_mark_input(tmp_path):
    sim = Simulation(_strip_prepare(tmp_path, group_tag=-4), out=tmp_path / "grp")
    sim.engine.setup()
    assert np.all(np.asarray(sim.particles.tag) == -4)
    bad = _write(tmp_path, "bad", 'alternate_material = "glas_marker"')
    with pytest.raises(CaseError) as e:
        load_case(bad)
    assert "prepare[0].alternate_material" in str(e.value)
    zero = tmp_path / "zero.toml"
    zero.write_text(CASE.format(h=0.0, extra="", group_tag=0))
    with pytest.raises(CaseError) as e:
        load_case(zero)
    assert "prepare[0].layer_thickness" in str(e.value) and "m" in str(e.value)


def _strip_prepare(tmp_path: Path, group_tag: int) -> Path:
    p = tmp_path / f"noprep{group_tag}.toml"
    p.write_text(CASE.format(h=H, extra="", group_tag=group_tag).split("[[prepare]]")[0])
    return p
