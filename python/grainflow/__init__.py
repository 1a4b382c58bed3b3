"""grainflow — unresolved CFD-DEM simulation of granular material and fluid.

The main entry points::

    import grainflow
    case = grainflow.load_case("cases/demo_collapse/case.toml")
    result = grainflow.run(case, out="out/demo")
    sim = grainflow.Simulation(case)      # step by step, with numpy views
    sim.advance(until=0.01)

See ``docs/`` for the user guide and the case reference.
"""

from __future__ import annotations

__version__ = "0.1.0"

from grainflow.case import CaseError, load_case, check_case  # noqa: E402

__all__ = ["__version__", "CaseError", "load_case", "check_case", "Simulation", "StaleViewError", "run"]


def __getattr__(name):
    # The run machinery is imported on first use: `import grainflow` for the case layer alone stays light.
    if name in ("Simulation", "StaleViewError", "run", "Result", "latest_checkpoint"):
        from grainflow import simulation

        return getattr(simulation, name)
    raise AttributeError(f"module 'grainflow' has no attribute {name!r}")
