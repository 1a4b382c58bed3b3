"""Fuzzing the case loader: TOML values of every type and range at every place of valid cases, unknown keys,
nested tables, deleted keys.

The property: ``check_case`` (which also builds the engine's side of the case) gives a Case or a CaseError
whose every problem starts with the dotted key it is about; a case it accepts holds no NaN anywhere, writes
itself back to TOML and reads back to the same resolved case. Anything else — another exception type from
Python or the engine, a NaN let through — fails the test with the generated case printed.
"""

from __future__ import annotations

import datetime as dt
import math
import sys
import tomllib
import warnings
from pathlib import Path

import pytest
from hypothesis import event, given
from hypothesis import strategies as st

sys.path.insert(0, str(Path(__file__).resolve().parent))

from grainflow.case import CaseError, check_case  # noqa: E402
from fuzz_util import fuzz_settings  # noqa: E402
from test_case_fuzz import base_case  # noqa: E402

# Every value TOML can hold (tomllib gives str, int, float, bool, datetimes, lists, tables), with the edges of
# each range: 64-bit integer limits, subnormals, ±inf, NaN, empty and non-ASCII strings.
SCALARS = st.one_of(
    st.integers(min_value=-(2**63), max_value=2**63 - 1),
    st.sampled_from([0, 1, -1, 2, 3, 50, 2**31, 2**63 - 1, -(2**63)]),
    st.floats(allow_nan=True, allow_infinity=True),
    st.sampled_from([0.0, -0.0, 5e-324, 1e-6, 0.5, 1.0, 1e308, math.inf, -math.inf, math.nan]),
    st.booleans(),
    st.text(max_size=12),
    st.sampled_from(["glass", "plexiglas", "x", "y", "z", "B", "A", "drag", "hertz", "epsd2", "lattice", "mesh",
                     "plane", "wall", "inlet", "1 mm", "", "none", "explicit", "implicit", "divided"]),
    st.datetimes(min_value=dt.datetime(1970, 1, 1), max_value=dt.datetime(2100, 1, 1)),
    st.dates(), st.times(),
)
VALUES = st.recursive(
    SCALARS,
    lambda inner: st.one_of(st.lists(inner, max_size=4),
                            st.dictionaries(st.sampled_from(["a", "b", "kind", "lo", "hi", "name", "x_lo", "zz"]),
                                            inner, max_size=3)),
    max_leaves=8,
)
KEYS = st.one_of(st.sampled_from(["kind", "name", "lo", "hi", "enabled", "dt", "radius", "velocity", "extra",
                                  "material", "unknown_key", "forces", "boundary", "motion", "pieces"]),
                 st.text(min_size=1, max_size=8))


def _base(which: int) -> dict:
    return base_case(bool(which % 2), which >= 2)


def _paths(d, pre=()):
    if isinstance(d, dict):
        for k, v in d.items():
            yield pre + (k,), d
            yield from _paths(v, pre + (k,))
    elif isinstance(d, list):
        for i, v in enumerate(d):
            yield pre + (i,), d
            yield from _paths(v, pre + (i,))


def _no_nan(v, where="case"):
    if isinstance(v, float):
        assert not math.isnan(v), f"{where} is NaN in an accepted case"
    elif isinstance(v, dict):
        for k, x in v.items():
            _no_nan(x, f"{where}.{k}")
    elif isinstance(v, list):
        for i, x in enumerate(v):
            _no_nan(x, f"{where}[{i}]")


@st.composite
def mangled_case(draw) -> dict:
    c = _base(draw(st.integers(0, 3)))
    for _ in range(draw(st.integers(1, 3))):
        places = list(_paths(c))
        path, parent = draw(st.sampled_from(places))
        target = c
        for k in path[:-1]:
            target = target[k]
        op = draw(st.sampled_from(["replace", "replace", "scale", "scale", "delete", "unknown_key", "nested"]))
        old = target[path[-1]]
        if op == "scale" and isinstance(old, (int, float)) and not isinstance(old, bool):
            # A plausible number pushed to the edge of its type: the derived quantities (volumes, contact times,
            # cell counts) must not overflow into an exception or an inf.
            # Integers (counts, cells, blocks) jump past any sane size at once: a merely large grid would be
            # allocated by the engine's check, which is not what this test is about.
            if isinstance(old, int):
                target[path[-1]] = old * draw(st.sampled_from([10**12, 10**300, -1, 0, 2]))
            else:
                target[path[-1]] = old * draw(st.sampled_from([1e300, 1e-300, -1.0, 1e10, 1e-10, 0.0, 1e6]))
        elif op == "replace":
            target[path[-1]] = draw(VALUES)
        elif op == "delete":
            del target[path[-1]]
        elif op == "unknown_key" and isinstance(target, dict):
            target[draw(KEYS)] = draw(VALUES)
        elif op == "nested" and isinstance(target, dict):
            target[path[-1]] = {draw(KEYS): draw(VALUES)}
    return c


def _case_property(n: int):
    @fuzz_settings(n)
    @given(c=mangled_case())
    def prop(c):
        try:
            with warnings.catch_warnings():
                # An overflow is a number that no longer means what the user wrote (a direction of 1e300 whose
                # norm overflows normalises to zero): a RuntimeWarning fails the property like an exception.
                warnings.simplefilter("error", RuntimeWarning)
                case = check_case(c)
        except CaseError as err:
            assert err.problems
            for p in err.problems:
                assert p.message.startswith(p.key), p
            event("refused")
            return
        event("accepted")
        _no_nan(case.to_dict())
        case.describe()
        again = check_case(tomllib.loads(case.to_toml()))
        assert again.to_dict() == case.to_dict()

    return prop


test_fuzz_case_loader = _case_property(250)
test_fuzz_case_loader_long = pytest.mark.slow(_case_property(20000))
