"""Readers of particle files named by ``insert[].file`` (CSV and LIGGGHTS data files, SI units).

CSV: a header line naming the columns; ``x, y, z`` are required, ``radius`` or
``diameter`` optional, ``vx, vy, vz`` optional; ``#`` starts a comment.
LIGGGHTS data file: the ``Atoms`` section of ``atom_style sphere``
(``id type diameter density x y z``), with an optional ``Velocities`` section.

Every error names the file and the line (counted from 1 in the file as it is,
comments and blank lines included), so that a user can go to the bad value;
numbers that are not finite (``nan``, ``inf``) are refused, since a particle
with such a position, radius or velocity would poison every contact it meets.
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np

__all__ = ["read_particle_file", "ParticleFileError"]


class ParticleFileError(ValueError):
    """A particle file cannot be read; the message says where and why."""


def _lines(path: Path) -> list[tuple[int, str]]:
    """(line number in the file, text without comment and surrounding blanks) of every non-empty line."""
    raw = path.read_bytes()
    try:
        text = raw.decode("utf-8")
    except UnicodeDecodeError as exc:
        line = raw.count(b"\n", 0, exc.start) + 1
        raise ParticleFileError(f"{path}: line {line} (byte offset {exc.start}): not UTF-8 text") from None
    out = []
    for lineno, ln in enumerate(text.splitlines(), start=1):
        ln = ln.split("#", 1)[0].strip()
        if ln:
            out.append((lineno, ln))
    return out


def _number(path: Path, lineno: int, column: str, text: str) -> float:
    try:
        v = float(text)
    except ValueError:
        raise ParticleFileError(f"{path}: line {lineno}, column {column}: '{text.strip()}' is not a number") from None
    if not math.isfinite(v):
        raise ParticleFileError(f"{path}: line {lineno}, column {column}: {text.strip()} is not a finite number")
    return v


def _read_csv(path: Path) -> dict[str, np.ndarray]:
    lines = _lines(path)
    if not lines:
        raise ParticleFileError(f"{path}: empty particle file")
    head_line, head = lines[0]
    header = [h.strip().lower() for h in head.split(",")]
    for need in ("x", "y", "z"):
        if need not in header:
            raise ParticleFileError(f"{path}: line {head_line}: the header must name columns x, y, z "
                                    f"(got {', '.join(header)})")
    dup = sorted({h for h in header if header.count(h) > 1})
    if dup:
        raise ParticleFileError(f"{path}: line {head_line}: column {', '.join(dup)} named more than once")
    rows = []
    for lineno, ln in lines[1:]:
        parts = ln.split(",")
        if len(parts) != len(header):
            raise ParticleFileError(f"{path}: line {lineno} has {len(parts)} values, the header has {len(header)}")
        rows.append([_number(path, lineno, h, p) for h, p in zip(header, parts)])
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
        bad = (t != np.round(t)) | (np.abs(t) >= 2**31)
        if np.any(bad):
            raise ParticleFileError(f"{path}: line {lines[1 + int(bad.argmax())][0]}, column tag: "
                                    "tags must be 32-bit integers")
        out["tag"] = t.astype(np.int32)
    return out


def _read_liggghts(path: Path) -> dict[str, np.ndarray]:
    lines = _lines(path)
    n_atoms = None
    for lineno, ln in lines[1:]:
        parts = ln.split()
        if len(parts) == 2 and parts[1] == "atoms":
            try:
                n_atoms = int(parts[0])
            except ValueError:
                raise ParticleFileError(f"{path}: line {lineno}: '{parts[0]}' atoms is not a count") from None
            if n_atoms < 0:
                raise ParticleFileError(f"{path}: line {lineno}: negative atom count {n_atoms}")
            break
    if n_atoms is None:
        raise ParticleFileError(f"{path}: no 'N atoms' line in the header of the LIGGGHTS data file")

    def section(name: str, columns: int, what: str) -> np.ndarray | None:
        for i, (lineno, ln) in enumerate(lines):
            if ln.split()[:1] == [name]:
                rows = []
                for lineno, ln in lines[i + 1:i + 1 + n_atoms]:
                    parts = ln.split()
                    if len(parts) < columns:
                        raise ParticleFileError(f"{path}: line {lineno}: {name} lines need {columns} values "
                                                f"({what}), found {len(parts)}")
                    rows.append([_number(path, lineno, str(c + 1), p) for c, p in enumerate(parts[:columns])])
                if len(rows) != n_atoms:
                    raise ParticleFileError(f"{path}: section {name} (line {lineno}) has {len(rows)} lines, "
                                            f"expected {n_atoms}")
                return np.array(rows, dtype=float).reshape(-1, columns)
        return None

    a = section("Atoms", 7, "id type diameter density x y z, atom_style sphere")
    if a is None:
        raise ParticleFileError(f"{path}: no Atoms section")
    a = a[np.argsort(a[:, 0], kind="stable")]  # keep the ids' order, as LIGGGHTS does
    out = {"position": a[:, 4:7].copy(), "radius": 0.5 * a[:, 2]}
    v = section("Velocities", 4, "id vx vy vz")
    if v is not None:
        out["velocity"] = v[np.argsort(v[:, 0], kind="stable")][:, 1:4].copy()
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
        If the file is malformed; the message names the file and the line.
    """
    path = Path(path)
    return _read_csv(path) if fmt == "csv" else _read_liggghts(path)
