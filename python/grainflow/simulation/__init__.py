"""Running a case: the engine's :class:`Simulation` (``engine``), a whole run with output (``runner``), particle
placement (``insertion``), packing preparation (``prepare``) and the progress display (``progress``)."""

from grainflow.simulation.engine import ParticleArray, Particles, Simulation, StaleViewError, wall_motion
from grainflow.simulation.runner import Result, latest_checkpoint, run

__all__ = ["Simulation", "StaleViewError", "ParticleArray", "Particles", "Result", "run", "latest_checkpoint",
           "wall_motion"]
