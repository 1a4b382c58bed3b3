"""Readers of particle files named by ``insert[].file`` (CSV and LIGGGHTS data files, SI units).

CSV: a header line naming the columns; ``x, y, z`` are required, ``radius`` or
``diameter`` optional, ``vx, vy, vz`` optional; ``#`` starts a comment.
LIGGGHTS data file: the ``Atoms`` section of ``atom_style sphere``
(``id type diameter density x y z``), with an optional ``Velocities`` section.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

__all__ = ["read_particle_file", "ParticleFileError"]


class ParticleFileError(ValueError):
    """A particle file cannot be read; the message says where and why."""


def _read_csv(path: Path) -> dict[str, np.ndarray]:
    lines = [ln.split("#", 1)[0].strip() for ln in path.read_text().splitlines()]
    lines = [ln for ln in lines if ln]
    if not lines:
        raise ParticleFileError(f"{path}: empty particle file")
    header = [h.strip().lower() for h in lines[0].split(",")]
    for need in ("x", "y", "z"):
        if need not in header:
            raise ParticleFileError(f"{path}: header line must name columns x, y, z (got {', '.join(header)})")
    rows = []
    for lineno, ln in enumerate(lines[1:], start=2):
        parts = ln.split(",")
        if len(parts) != len(header):
            raise ParticleFileError(f"{path}: data line {lineno} has {len(parts)} values, header has {len(header)}")
        try:
            rows.append([float(p) for p in parts])
        except ValueError as exc:
            raise ParticleFileError(f"{path}: data line {lineno}: {exc}") from None
    data = np.array(rows, dtype=float).reshape(-1, len(header))
    col = {h: data[:, i] for i, h in enumerate(header)}
    out = {"position": np.column_stack([col["x"], col["y"], col["z"]])}
    if "radius" in col:
        out["radius"] = col["radius"]
    elif "diameter" in col:
        out["radius"] = 0.5 * col["diameter"]
    if all(c in col for c in ("vx", "vy", "vz")):
        out["velocity"] = np.column_stack([col["vx"], col["vy"], col["vz"]])
    if "tag" in col:
        t = col["tag"]
        if np.any(t != np.round(t)) or np.any(np.abs(t) >= 2**31):
            raise ParticleFileError(f"{path}: column tag must hold 32-bit integers")
        out["tag"] = t.astype(np.int32)
    return out


def _read_liggghts(path: Path) -> dict[str, np.ndarray]:
    lines = [ln.split("#", 1)[0].rstrip() for ln in path.read_text().splitlines()]
    n_atoms = None
    for ln in lines[1:]:
        parts = ln.split()
        if len(parts) == 2 and parts[1] == "atoms":
            n_atoms = int(parts[0])
    if n_atoms is None:
        raise ParticleFileError(f"{path}: no 'N atoms' line in the header of the LIGGGHTS data file")

    def section(name: str) -> list[list[float]] | None:
        for i, ln in enumerate(lines):
            if ln.strip().split()[:1] == [name]:
                rows, j = [], i + 1
                while j < len(lines) and not lines[j].strip():
                    j += 1
                while j < len(lines) and lines[j].strip() and len(rows) < n_atoms:
                    rows.append([float(p) for p in lines[j].split()])
                    j += 1
                if len(rows) != n_atoms:
                    raise ParticleFileError(f"{path}: section {name} has {len(rows)} lines, expected {n_atoms}")
                return rows
        return None

    atoms = section("Atoms")
    if atoms is None:
        raise ParticleFileError(f"{path}: no Atoms section")
    a = np.array(atoms, dtype=float)
    if a.shape[1] < 7:
        raise ParticleFileError(f"{path}: Atoms lines need 'id type diameter density x y z' (atom_style sphere)")
    order = np.argsort(a[:, 0], kind="stable")  # keep the ids' order, as LIGGGHTS does
    a = a[order]
    out = {"position": a[:, 4:7].copy(), "radius": 0.5 * a[:, 2]}
    vel = section("Velocities")
    if vel is not None:
        v = np.array(vel, dtype=float)
        v = v[np.argsort(v[:, 0], kind="stable")]
        out["velocity"] = v[:, 1:4].copy()
    return out


def read_particle_file(path: str | Path, fmt: str) -> dict[str, np.ndarray]:
    """Read a particle file.

    Parameters
    ----------
    path : str or Path
        The file.
    fmt : {"csv", "liggghts_data"}
        Its format.

    Returns
    -------
    dict
        ``position`` : ndarray (n, 3), m; optionally ``radius`` : ndarray (n,), m and
        ``velocity`` : ndarray (n, 3), m/s.

    Raises
    ------
    ParticleFileError
        If the file is malformed.
    """
    path = Path(path)
    return _read_csv(path) if fmt == "csv" else _read_liggghts(path)
