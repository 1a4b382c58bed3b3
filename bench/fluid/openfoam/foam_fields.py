#!/usr/bin/env python3
"""Accuracy figures of an OpenFOAM icoFoam run of the fluid benchmark.

    foam_fields.py CASE_DIR

Reads the mesh (constant/polyMesh/owner, neighbour) and the last written time's U and phi (ASCII or binary,
label 32 bit, scalar 64 bit) and prints one line

    RESULT max_div_dt=<max over cells of |Σ_f φ_f| Δt / V> kinetic_energy_J=<½ Σ_c |U_c|² V_c at ρ = 1>

with V = (L/N)³ from the uniform blockMesh cube (L = 0.1 m) and Δt from system/controlDict. The boundary
fluxes are taken as zero: every patch of the case is a wall whose velocity is tangential (U·n = 0), so φ_b = 0
exactly. max|∇·u|Δt is the same quantity grainflow's max_continuity_error()·Δt reports (largest per-cell
net outflow of the conservative face fluxes), not icoFoam's printed "sum local" (a volume-weighted mean).
"""
import os
import re
import sys

import numpy as np


def _body(path):
    with open(path, "rb") as f:
        data = f.read()
    binary = re.search(rb"format\s+binary\s*;", data[:2000]) is not None
    return data, binary


def _read_list(data, binary, start, kind):
    """The list whose '<count>(' starts at or after offset start; kind 'vector', 'scalar' or 'label'."""
    m = re.compile(rb"(\d+)\s*\(").search(data, start)
    n = int(m.group(1))
    p = m.end()
    width = {"vector": 3, "scalar": 1, "label": 1}[kind]
    if binary:
        dtype = np.int32 if kind == "label" else np.float64
        a = np.frombuffer(data, dtype=dtype, count=n * width, offset=p)
    else:
        end = data.index(b")\n;", p) if kind != "label" else data.rindex(b")")
        txt = data[p:end].replace(b"(", b" ").replace(b")", b" ")
        a = np.array(txt.split(), dtype=np.int64 if kind == "label" else np.float64)
        assert a.size == n * width, (a.size, n, width)
    return a.reshape(n, width) if width > 1 else a


def read_labels(path):
    data, binary = _body(path)
    hdr_end = data.index(b"}", data.index(b"FoamFile")) + 1
    return _read_list(data, binary, hdr_end, "label")


def read_internal(path, kind):
    data, binary = _body(path)
    m = re.compile(rb"internalField\s+nonuniform\s+List<\w+>").search(data)
    if m is None:
        raise SystemExit(f"foam_fields.py: {path}: no nonuniform internalField")
    return _read_list(data, binary, m.end(), kind)


def main():
    case = sys.argv[1]
    ctrl = open(os.path.join(case, "system", "controlDict")).read()
    dt = float(re.search(r"^deltaT\s+([^;]+);", ctrl, re.M).group(1))
    bmd = open(os.path.join(case, "system", "blockMeshDict")).read()
    n = int(re.search(r"^N\s+(\d+);", bmd, re.M).group(1))
    L = 0.1
    times = [d for d in os.listdir(case) if re.fullmatch(r"[0-9.eE+-]+", d) and float(d) > 0]
    if not times:
        raise SystemExit(f"foam_fields.py: no time directory > 0 in {case}")
    last = os.path.join(case, max(times, key=float))
    owner = read_labels(os.path.join(case, "constant", "polyMesh", "owner"))
    neigh = read_labels(os.path.join(case, "constant", "polyMesh", "neighbour"))
    U = read_internal(os.path.join(last, "U"), "vector")
    phi = read_internal(os.path.join(last, "phi"), "scalar")
    ncell = U.shape[0]
    assert ncell == n**3 and phi.size == neigh.size, (ncell, n, phi.size, neigh.size)
    V = (L / n) ** 3
    net = np.zeros(ncell)
    ni = neigh.size
    np.add.at(net, owner[:ni], phi)  # φ_f > 0 leaves the owner ...
    np.subtract.at(net, neigh, phi)  # ... and enters the neighbour
    div_dt = np.abs(net).max() / V * dt
    ke = 0.5 * (U**2).sum() * V
    print(f"RESULT max_div_dt={div_dt:.3e} kinetic_energy_J={ke:.10e} time={os.path.basename(last)}")


if __name__ == "__main__":
    main()
