"""Reading a run's particle series: ``particles.pvd`` → ``.pvtu`` → ``.vtu`` pieces (appended raw).

The engine writes VTK XML with appended raw data and a UInt64 (or UInt32) block header
(docs/decisions/0003-output-formats.md). This reader needs numpy only, so the analysis does not
depend on meshio or VTK.
"""

from __future__ import annotations

import re
import xml.etree.ElementTree as ET
from dataclasses import dataclass
from pathlib import Path

import numpy as np

__all__ = ["ParticleFrame", "read_pvd", "read_vtu", "read_frame", "read_series"]

_VTK_DTYPES = {
    "Int8": "i1", "UInt8": "u1", "Int16": "i2", "UInt16": "u2", "Int32": "i4", "UInt32": "u4",
    "Int64": "i8", "UInt64": "u8", "Float32": "f4", "Float64": "f8",
}


@dataclass
class ParticleFrame:
    """All particles of one output time, in id order (SI units).

    Attributes
    ----------
    time : float, s
    id : ndarray (n,), int
    type : ndarray (n,), int
        Material index (order of ``[[materials]]`` in the case).
    radius : ndarray (n,), m
    mass : ndarray (n,), kg
    x : ndarray (n, 3), m
    v : ndarray (n, 3), m/s
    omega : ndarray (n, 3), 1/s
    tag : ndarray (n,), int
        User labels (marker layers, insert groups' ``tag``); zeros for output written before tags existed.
    """

    time: float
    id: np.ndarray
    type: np.ndarray
    radius: np.ndarray
    mass: np.ndarray
    x: np.ndarray
    v: np.ndarray
    omega: np.ndarray
    tag: np.ndarray | None = None

    def __post_init__(self) -> None:
        if self.tag is None:
            self.tag = np.zeros(len(self.id), np.int32)

    def __len__(self) -> int:
        return len(self.id)


def read_pvd(path: str | Path) -> list[tuple[float, Path]]:
    """Time steps of a ``.pvd`` collection as (time [s], file path), sorted by time."""
    path = Path(path)
    root = ET.parse(path).getroot()
    out = [(float(ds.get("timestep")), path.parent / ds.get("file")) for ds in root.iter("DataSet")]
    return sorted(out, key=lambda e: e[0])


def read_vtu(path: str | Path) -> dict[str, np.ndarray]:
    """Point arrays of one ``.vtu`` piece (appended raw or ascii), plus ``Points``.

    Returns
    -------
    dict
        Name → array of shape (n,) or (n, components).
    """
    path = Path(path)
    raw = path.read_bytes()
    cut = raw.find(b"<AppendedData")
    head = raw[:cut].decode() if cut >= 0 else raw.decode()
    header_type = re.search(r'header_type="(\w+)"', head)
    hdt = np.dtype(_VTK_DTYPES[header_type.group(1)] if header_type else "u4").newbyteorder("<")
    n = int(re.search(r'NumberOfPoints="(\d+)"', head).group(1))
    base = raw.find(b"_", cut) + 1 if cut >= 0 else -1
    arrays: dict[str, np.ndarray] = {}
    for m in re.finditer(r"<DataArray([^>]*?)(/?)>", head):
        attrs = dict(re.findall(r'(\w+)="([^"]*)"', m.group(1)))
        name = attrs.get("Name", "")
        if name in ("connectivity", "offsets", "types"):
            continue
        dt = np.dtype(_VTK_DTYPES[attrs["type"]]).newbyteorder("<")
        nc = int(attrs.get("NumberOfComponents", "1"))
        if attrs.get("format") == "appended":
            off = base + int(attrs["offset"])
            nbytes = int(np.frombuffer(raw, hdt, 1, off)[0])
            a = np.frombuffer(raw, dt, nbytes // dt.itemsize, off + hdt.itemsize).astype(dt.newbyteorder("="))
        elif attrs.get("format") == "ascii":
            end = head.find("</DataArray>", m.end())
            a = np.array(head[m.end():end].split(), dtype=dt.newbyteorder("="))
        else:
            raise ValueError(f"{path}: DataArray {name!r} has format {attrs.get('format')!r}; "
                             "this reader handles appended (raw) and ascii")
        if a.size != n * nc:
            raise ValueError(f"{path}: DataArray {name!r} holds {a.size} values, expected {n} x {nc}")
        arrays[name] = a.reshape(n, nc) if nc > 1 else a
    return arrays


def read_frame(path: str | Path, time: float = float("nan")) -> ParticleFrame:
    """One output time from a ``.pvtu`` (all its pieces) or a single ``.vtu``, sorted by id."""
    path = Path(path)
    if path.suffix == ".pvtu":
        root = ET.parse(path).getroot()
        pieces = [read_vtu(path.parent / p.get("Source")) for p in root.iter("Piece")]
    else:
        pieces = [read_vtu(path)]
    pieces = [p for p in pieces if len(p.get("id", ())) > 0]
    if not pieces:
        z1, z3 = np.zeros(0), np.zeros((0, 3))
        return ParticleFrame(time, z1.astype(np.int64), z1.astype(np.int32), z1, z1, z3, z3, z3)
    cat = {k: np.concatenate([p[k] for p in pieces]) for k in pieces[0]}
    order = np.argsort(cat["id"], kind="stable")
    return ParticleFrame(time, cat["id"][order], cat["type"][order], cat["radius"][order], cat["mass"][order],
                         cat["Points"][order], cat["v"][order], cat["omega"][order],
                         cat["tag"][order] if "tag" in cat else None)


def read_series(run_dir: str | Path, *, t_min: float = -np.inf, every: int = 1) -> list[ParticleFrame]:
    """Frames of ``run_dir/particles.pvd`` at times ≥ t_min [s], every ``every``-th one (the last always)."""
    steps = [(t, f) for t, f in read_pvd(Path(run_dir) / "particles.pvd") if t >= t_min - 1e-12]
    pick = list(range(0, len(steps), max(1, every)))
    if steps and pick[-1] != len(steps) - 1:
        pick.append(len(steps) - 1)
    return [read_frame(steps[i][1], steps[i][0]) for i in pick]
