"""Read grainflow's VTK output back with independent readers.

The engine writes VTK XML with raw appended binary data (docs/decisions/0003-output-formats.md). Here the
files are opened by code that shares nothing with the writer: ``meshio`` (a test dependency) for the
unstructured grids, and Kitware's own ``vtk`` package, when installed, for every format including the
parallel masters. The writer copies memory, so every value must come back bit for bit: the comparisons are
exact (``np.array_equal``), not approximate.
"""

import xml.etree.ElementTree as ET
from pathlib import Path

import numpy as np
import pytest

engine = pytest.importorskip(
    "grainflow._engine", reason="grainflow._engine is not built (pip install -e . builds it)"
)
meshio = pytest.importorskip("meshio", reason="meshio is a test dependency: pip install grainflow[test]")

RNG = np.random.default_rng(20261214)


def _particles(n=17):
    x = RNG.random((n, 3)) * np.array([0.1, 0.2, 0.3]) - 0.05
    x[0] = [0.1, -0.0, 1.0 / 3.0]  # values a text round trip would spoil
    return {
        "x": x,
        "id": (np.int64(1) << 60) + np.arange(n, dtype=np.int64),  # beyond float64 precision
        "type": (np.arange(n) % 3).astype(np.int32),
        "radius": 1e-3 * (1.0 + RNG.random(n)),
        "v": RNG.standard_normal((n, 3)),
    }


def _vtk():
    vtk = pytest.importorskip("vtk", reason="the vtk package is optional (pip install vtk)")
    from vtk.util import numpy_support

    return vtk, numpy_support


def _read_vtk(reader_cls, path):
    vtk, _ = _vtk()
    r = getattr(vtk, reader_cls)()
    r.SetFileName(str(path))
    r.Update()
    assert r.GetErrorCode() == 0, f"{reader_cls} failed on {path}"
    return r.GetOutput()


def _np(vtk_array):
    _, numpy_support = _vtk()
    assert vtk_array is not None
    return numpy_support.vtk_to_numpy(vtk_array)


# ---------------------------------------------------------------- meshio


def test_particles_vtu_meshio(tmp_path):
    p = _particles()
    path = tmp_path / "particles.vtu"
    engine.write_particles_vtu(str(path), p["x"], {k: p[k] for k in ("id", "type", "radius", "v")})
    m = meshio.read(path)
    assert np.array_equal(m.points, p["x"])
    assert [c.type for c in m.cells] == ["vertex"]
    assert np.array_equal(m.cells[0].data.ravel(), np.arange(len(p["x"])))
    for k in ("id", "type", "radius", "v"):
        assert m.point_data[k].dtype == p[k].dtype, k
        assert np.array_equal(m.point_data[k], p[k]), k
    assert not list(tmp_path.glob("*.tmp"))


def test_particles_vtu_meshio_with_coinciding_offsets(tmp_path):
    # 120 particles with int64 id, int32 type and int32 tag: in document order the base64 offset meshio
    # gives the third array (1292 + 652) equals the raw offset of the fourth (968 + 488 + 488 = 1944), and a
    # reader that looks arrays up by offset while rewriting them takes the wrong one (the engine writes the
    # blocks in reverse order for that reason, io/vtk_xml.cpp Appended).
    rng = np.random.default_rng(4)
    n = 120
    x = rng.random((n, 3))
    arrays = {"id": np.arange(n, dtype=np.int64) + 7, "type": (np.arange(n) % 3).astype(np.int32),
              "tag": (np.arange(n) // 10).astype(np.int32), "radius": rng.random(n), "v": rng.random((n, 3))}
    path = tmp_path / "p.vtu"
    engine.write_particles_vtu(str(path), x, arrays)
    m = meshio.read(path)
    assert np.array_equal(m.points, x)
    for k, a in arrays.items():
        assert m.point_data[k].shape == a.shape, k
        assert np.array_equal(m.point_data[k], a), k


def test_triangle_mesh_vtu_meshio(tmp_path):
    pts = np.array([[0, 0, 0], [1, 0, 0], [1, 1, 0], [0, 1, 0.25], [0.5, 0.5, 1]], dtype=float)
    tri = np.array([[0, 1, 4], [1, 2, 4], [2, 3, 4], [3, 0, 4]], dtype=np.int64)
    path = tmp_path / "wall.vtu"
    engine.write_mesh(str(path), pts, tri, {"h": pts[:, 2].copy()}, {"patch": np.arange(4, dtype=np.int32)})
    m = meshio.read(path)
    assert np.array_equal(m.points, pts)
    assert [c.type for c in m.cells] == ["triangle"]
    assert np.array_equal(m.cells[0].data, tri)
    assert np.array_equal(m.point_data["h"], pts[:, 2])
    assert np.array_equal(m.cell_data["patch"][0], np.arange(4))


def test_pvd_series_lists_readable_steps(tmp_path):
    series = engine.PvdSeries(str(tmp_path / "particles.pvd"))
    out = tmp_path / "out"
    out.mkdir()
    times = [0.0, 0.05, 0.1]
    for k, t in enumerate(times):
        p = _particles(5 + k)
        f = out / f"particles_{k:06d}.vtu"
        engine.write_particles_vtu(str(f), p["x"], {"radius": p["radius"]})
        series.add(t, str(f))
        # valid XML after every step, with every step so far
        root = ET.parse(tmp_path / "particles.pvd").getroot()
        assert root.get("type") == "Collection"
        assert len(list(root.iter("DataSet"))) == k + 1
    entries = list(ET.parse(tmp_path / "particles.pvd").getroot().iter("DataSet"))
    assert [float(e.get("timestep")) for e in entries] == times
    for k, e in enumerate(entries):
        m = meshio.read(tmp_path / e.get("file"))  # relative to the .pvd's folder
        assert len(m.points) == 5 + k
    resumed = engine.PvdSeries.resume(str(tmp_path / "particles.pvd"), 0.05)
    assert [e[0] for e in resumed.entries] == [0.0, 0.05]


def test_checkpoint_file_round_trip_and_corruption(tmp_path):
    path = tmp_path / "state.gfc"
    sections = {"dem": bytes(range(256)) * 3, "rng": b"\x00\x01", "sim": b""}
    engine.write_checkpoint_file(str(path), sections)
    assert engine.read_checkpoint_file(str(path)) == sections
    data = bytearray(path.read_bytes())
    data[len(data) // 2] ^= 0x01
    bad = tmp_path / "bad.gfc"
    bad.write_bytes(bytes(data))
    with pytest.raises(RuntimeError, match="bad.gfc"):
        engine.read_checkpoint_file(str(bad))
    bad.write_bytes(path.read_bytes()[:-5])
    with pytest.raises(RuntimeError, match="truncated"):
        engine.read_checkpoint_file(str(bad))


def test_bad_arrays_are_refused(tmp_path):
    # The engine throws gf::core::InputError, bound to a ValueError subclass; EngineError is accepted too
    # so this test checks the refusal and its wording, not the order of the exception registrations.
    refused = (ValueError, engine.EngineError)
    x = np.zeros((3, 3))
    with pytest.raises(refused, match="dtype"):
        engine.write_particles_vtu(str(tmp_path / "a.vtu"), x, {"r": np.zeros(3, dtype=np.float32)})
    with pytest.raises(refused, match="size"):
        engine.write_particles_vtu(str(tmp_path / "a.vtu"), x, {"r": np.zeros(4)})
    with pytest.raises(refused, match="vtu or .vtp"):
        engine.write_mesh(str(tmp_path / "a.stl"), x, np.array([[0, 1, 2]], dtype=np.int64))
    assert not list(tmp_path.iterdir())


# ---------------------------------------------------------------- vtk


def test_particles_vtu_vtk(tmp_path):
    p = _particles()
    path = tmp_path / "particles.vtu"
    engine.write_particles_vtu(str(path), p["x"], {k: p[k] for k in ("id", "type", "radius", "v")})
    g = _read_vtk("vtkXMLUnstructuredGridReader", path)
    assert g.GetNumberOfPoints() == len(p["x"])
    assert g.GetNumberOfCells() == len(p["x"])
    assert g.GetCellType(0) == 1  # VTK_VERTEX
    assert np.array_equal(_np(g.GetPoints().GetData()), p["x"])
    pd = g.GetPointData()
    for k in ("id", "type", "radius", "v"):
        a = _np(pd.GetArray(k))
        assert a.dtype == p[k].dtype, k
        assert np.array_equal(a, p[k]), k


def test_triangle_mesh_vtp_vtk(tmp_path):
    pts = np.array([[0, 0, 0], [1, 0, 0], [1, 1, 0], [0, 1, 0]], dtype=float)
    tri = np.array([[0, 1, 2], [0, 2, 3]], dtype=np.int64)
    path = tmp_path / "wall.vtp"
    engine.write_mesh(str(path), pts, tri, {}, {"area": np.array([0.5, 0.5])})
    g = _read_vtk("vtkXMLPolyDataReader", path)
    assert g.GetNumberOfPolys() == 2
    assert np.array_equal(_np(g.GetPoints().GetData()), pts)
    polys = g.GetPolys()
    assert np.array_equal(_np(polys.GetConnectivityArray()), tri.ravel())
    assert np.array_equal(_np(polys.GetOffsetsArray()), [0, 3, 6])
    assert np.array_equal(_np(g.GetCellData().GetArray("area")), [0.5, 0.5])


def _grid(nx=5, ny=3, nz=4):
    x = np.cumsum(np.r_[0.0, 0.1 * 1.2 ** np.arange(nx)])  # stretched along x
    y = np.linspace(-0.5, 0.5, ny + 1)
    z = np.linspace(0.0, 0.4, nz + 1)
    k, j, i = np.meshgrid(np.arange(nz), np.arange(ny), np.arange(nx), indexing="ij")
    p = i + 10.0 * j + 100.0 * k + 1.0 / 7.0  # shape (nz, ny, nx): x fastest
    u = np.stack([p, -p, 2 * p], axis=-1)
    return x, y, z, p, u


def test_grid_vtr_vtk(tmp_path):
    x, y, z, p, u = _grid()
    path = tmp_path / "fluid.vtr"
    engine.write_grid_vtr(str(path), x, y, z, {"p": p, "u": u}, lo=(2, 0, 1))
    g = _read_vtk("vtkXMLRectilinearGridReader", path)
    assert g.GetExtent() == (2, 2 + len(x) - 1, 0, len(y) - 1, 1, 1 + len(z) - 1)
    assert np.array_equal(_np(g.GetXCoordinates()), x)
    assert np.array_equal(_np(g.GetYCoordinates()), y)
    assert np.array_equal(_np(g.GetZCoordinates()), z)
    assert g.GetNumberOfCells() == p.size
    assert np.array_equal(_np(g.GetCellData().GetArray("p")), p.ravel())
    assert np.array_equal(_np(g.GetCellData().GetArray("u")), u.reshape(-1, 3))


def test_pvtr_of_two_pieces_vtk(tmp_path):
    x, y, z, p, u = _grid(nx=6)
    nx, ny, nz = len(x) - 1, len(y) - 1, len(z) - 1
    pieces = []
    for b, (i0, i1) in enumerate([(0, 4), (4, 6)]):
        src = f"fluid_b{b:05d}.vtr"
        engine.write_grid_vtr(
            str(tmp_path / src), x[i0 : i1 + 1], y, z, {"p": np.ascontiguousarray(p[:, :, i0:i1])}, lo=(i0, 0, 0)
        )
        pieces.append(((i0, 0, 0), (i1, ny, nz), src))
    engine.write_pvtr(str(tmp_path / "fluid.pvtr"), (0, 0, 0), (nx, ny, nz), [("p", 1)], pieces)
    root = ET.parse(tmp_path / "fluid.pvtr").getroot()
    assert root.find("PRectilinearGrid").get("WholeExtent") == f"0 {nx} 0 {ny} 0 {nz}"
    assert [e.get("Extent") for e in root.iter("Piece")] == [f"0 4 0 {ny} 0 {nz}", f"4 6 0 {ny} 0 {nz}"]
    g = _read_vtk("vtkXMLPRectilinearGridReader", tmp_path / "fluid.pvtr")
    assert g.GetExtent() == (0, nx, 0, ny, 0, nz)
    assert np.array_equal(_np(g.GetXCoordinates()), x)
    assert np.array_equal(_np(g.GetCellData().GetArray("p")), p.ravel())


def test_pvtu_of_rank_pieces_vtk(tmp_path):
    p = _particles()
    master = engine.write_particles_parallel(str(tmp_path), "particles_000000", p["x"], {"id": p["id"], "v": p["v"]})
    assert Path(master) == tmp_path / "particles_000000.pvtu"
    sources = [e.get("Source") for e in ET.parse(master).getroot().iter("Piece")]
    assert sources == [f"particles_000000_r{r:05d}.vtu" for r in range(engine.mpi_size())]
    g = _read_vtk("vtkXMLPUnstructuredGridReader", master)
    if engine.mpi_size() == 1:
        assert np.array_equal(_np(g.GetPoints().GetData()), p["x"])
        assert np.array_equal(_np(g.GetPointData().GetArray("id")), p["id"])
        assert np.array_equal(_np(g.GetPointData().GetArray("v")), p["v"])
