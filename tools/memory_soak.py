#!/usr/bin/env python3
"""Resident memory of a DEM run over many steps: does it grow?

Runs a case step by step through the public API (``grainflow.Simulation.advance``) in chunks, reads the
process's resident set size (VmRSS of /proc/self/status) after each chunk, and reports the growth after a
warm-up (the first chunks allocate the neighbour lists, contact histories and the engine's buffers).

    .venv/bin/python tools/memory_soak.py --steps 1000000            # tests/cases/small_pile.toml, 120 spheres
    .venv/bin/python tools/memory_soak.py CASE.toml --steps 200000 --chunk 10000 --bound-kib 1024

Exit status 1 when the growth after the warm-up exceeds ``--bound-kib``.
"""

from __future__ import annotations

import argparse
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]


def rss_kib() -> int:
    """Resident set size of this process [KiB] (Linux)."""
    for line in Path("/proc/self/status").read_text().splitlines():
        if line.startswith("VmRSS:"):
            return int(line.split()[1])
    raise RuntimeError("no VmRSS in /proc/self/status")


def soak(case: Path, steps: int, chunk: int, warmup: int) -> dict:
    """Advance ``case`` by ``steps`` DEM steps in chunks; RSS after each chunk.

    Returns ``{"rss": [KiB per chunk], "steps": [step after each chunk], "growth_kib": RSS growth from the end
    of the warm-up to the end, "wall_s": seconds}``."""
    import grainflow

    with tempfile.TemporaryDirectory() as out:
        sim = grainflow.Simulation(case, out=out)
        sim.engine.setup()
        rss, at = [], []
        t0 = time.perf_counter()
        while sim.step < steps:
            sim.advance(steps=min(chunk, steps - sim.step))
            sim.diagnostics()  # the per-output work of a run, so that its allocations are in the measurement
            rss.append(rss_kib())
            at.append(sim.step)
        wall = time.perf_counter() - t0
    k = next((i for i, s in enumerate(at) if s >= warmup), 0)
    return {"rss": rss, "steps": at, "growth_kib": rss[-1] - rss[k], "peak_after_warmup_kib": max(rss[k:]) - rss[k],
            "wall_s": wall}


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("case", nargs="?", default=str(ROOT / "tests" / "cases" / "small_pile.toml"))
    ap.add_argument("--steps", type=int, default=1_000_000)
    ap.add_argument("--chunk", type=int, default=20_000)
    ap.add_argument("--warmup", type=int, default=50_000, help="steps before the reference RSS is taken")
    ap.add_argument("--bound-kib", type=int, default=1024, help="allowed growth after the warm-up [KiB]")
    a = ap.parse_args(argv)
    r = soak(Path(a.case), a.steps, a.chunk, a.warmup)
    for s, m in zip(r["steps"], r["rss"]):
        print(f"step {s:>9d}  rss {m:>8d} KiB")
    print(f"{a.steps} steps in {r['wall_s']:.1f} s; RSS growth after {a.warmup} steps: {r['growth_kib']} KiB "
          f"(peak {r['peak_after_warmup_kib']} KiB; bound {a.bound_kib} KiB)")
    return 0 if r["peak_after_warmup_kib"] <= a.bound_kib else 1


if __name__ == "__main__":
    sys.exit(main())
