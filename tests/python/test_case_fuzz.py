"""Robustness: any mangled case gives a Case or a CaseError, never another exception.

Values of wrong types, out-of-range numbers and deleted keys are put at random places
of valid DEM and CFD cases (fixed seed, so the test is reproducible).
"""

import copy
import random
import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[2] / "python"))
sys.path.insert(0, str(Path(__file__).resolve().parent))

from grainflow.case import CaseError, check_case  # noqa: E402
from test_case_good import GATE, cfd_case, dem_case  # noqa: E402

BAD_VALUES = ["x", "1 mm", -1, 0, 0.0, -1.5, 1e30, [], [1], [1, 2, 3], [1.0, 2.0], {}, {"a": 1}, True,
              [True, False, True], float("inf"), float("nan"), [[1, 2, 3]], "glass", ["drag"], 3, [0, 0, 0]]


def _paths(d, pre=()):
    if isinstance(d, dict):
        for k, v in d.items():
            yield pre + (k,)
            yield from _paths(v, pre + (k,))
    elif isinstance(d, list):
        for i, v in enumerate(d):
            yield pre + (i,)
            yield from _paths(v, pre + (i,))


def base_case(cfd: bool, slice_: bool) -> dict:
    """A valid case to mangle: DEM or coupled, with a mesh gate; slice_: a periodic, stretched, B-model slice."""
    c = cfd_case() if cfd else dem_case()
    c["walls"].append(copy.deepcopy(GATE))
    if slice_:
        c["domain"]["periodic"] = [False, True, False]
        c["domain"]["stretching"] = [{"axis": "x", "kind": "tanh", "beta": 2.0}]
        c["cfd"] = {"enabled": True, "rho_f": 1000.0, "nu_f": 1e-6, "vans_model": "B",
                    "boundary": {"y_lo": {"kind": "slip"}, "z_hi": {"kind": "inlet", "velocity": [0, 0, 1.0]}}}
        c["coupling"] = {"void_fraction": "diffusion", "forces": ["drag", "buoyancy"]}
    return c


def _base(trial):
    return base_case(bool(trial % 2), trial % 3 == 0)


def test_mangled_cases_never_crash():
    rng = random.Random(20261214)
    outcomes = {"case": 0, "error": 0}
    for trial in range(600):
        c = _base(trial)
        paths = list(_paths(c))
        for _ in range(rng.randint(1, 3)):
            path = rng.choice(paths)
            target = c
            try:
                for k in path[:-1]:
                    target = target[k]
                if rng.random() < 0.2:
                    del target[path[-1]]
                else:
                    target[path[-1]] = copy.deepcopy(rng.choice(BAD_VALUES))
            except (KeyError, IndexError, TypeError):
                pass  # an earlier mutation changed the structure under this path
        try:
            case = check_case(c)
            case.describe()
            case.to_toml()
            outcomes["case"] += 1
        except CaseError as err:
            outcomes["error"] += 1
            for p in err.problems:
                assert p.message.startswith(p.key), p
    assert outcomes["error"] > 0 and outcomes["case"] > 0, outcomes
