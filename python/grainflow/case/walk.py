"""Generic, schema-driven check of one table: types, ranges, names, unknown keys, defaults.

Cross-field rules (materials that must exist, Model A/B force sets, ...) live
in :mod:`grainflow.case.validate`; this module only knows the declarations.
"""

from __future__ import annotations

import copy
import math
import re
from typing import Any

from .errors import Collector
from .spec import DERIVED, OPTIONAL, REQUIRED, Key, Table, format_value

__all__ = ["walk_table", "check_value", "BAD"]

#: Returned for a value that failed its check (it is left out of the resolved case).
BAD = object()

# A number followed by letters, e.g. "2149.4 MPa", "3 mm", "1e-6 m^2/s".
_NUMBER_WITH_UNIT = re.compile(r"^\s*[-+]?(\d+\.?\d*|\.\d+)([eE][-+]?\d+)?\s*[A-Za-zµ°%][\w/^*·²³°%. -]*$")
_PLAIN_NUMBER = re.compile(r"^\s*[-+]?(\d+\.?\d*|\.\d+)([eE][-+]?\d+)?\s*$")


def _is_number(x: Any) -> bool:
    return isinstance(x, (int, float)) and not isinstance(x, bool)


def _string_for_number(col: Collector, key: str, value: str, decl: Key) -> None:
    if _NUMBER_WITH_UNIT.match(value):
        col.bad_value(key, value, decl,
                      f"values are SI numbers without units; write the number in {decl.unit}, not a string "
                      "with a unit")
    elif _PLAIN_NUMBER.match(value):
        col.bad_value(key, value, decl, "wrong type: expected a number, got a string (remove the quotes)")
    else:
        col.bad_value(key, value, decl, f"wrong type: expected a number ({decl.unit}), got a string")


def _check_float(col: Collector, key: str, x: Any, decl: Key, whole: Any = None) -> Any:
    shown = x if whole is None else whole
    if isinstance(x, str):
        _string_for_number(col, key, x, decl)
        return BAD
    if not _is_number(x):
        col.bad_value(key, shown, decl, f"wrong type: expected a number, got {type(x).__name__}")
        return BAD
    x = float(x)
    if math.isnan(x) or (math.isinf(x) and not decl.allow_inf):
        col.bad_value(key, shown, decl, "not a finite number")
        return BAD
    if decl.range is not None and not decl.range.contains(x):
        reason = "out of range"
        if decl.unit == "Pa" and x > 0 and decl.range.contains(x * 1e6):
            # the dissertation prints E in N/mm² (docs/theory/README.md §0.3)
            reason += f" (a value in MPa? In Pa it is {format_value(x * 1e6)})"
        col.bad_value(key, shown, decl, reason)
        return BAD
    return x


def _check_int(col: Collector, key: str, x: Any, decl: Key, whole: Any = None) -> Any:
    shown = x if whole is None else whole
    if isinstance(x, str):
        _string_for_number(col, key, x, decl)
        return BAD
    if isinstance(x, bool) or not isinstance(x, int):
        col.bad_value(key, shown, decl, f"wrong type: expected an integer, got {type(x).__name__}")
        return BAD
    if decl.range is not None and not decl.range.contains(x):
        col.bad_value(key, shown, decl, "out of range")
        return BAD
    return x


def _check_vector(col: Collector, key: str, x: Any, decl: Key, elem: str, n: int | None) -> Any:
    if not isinstance(x, list):
        if isinstance(x, str) and elem == "float":
            _string_for_number(col, key, x, decl)
        else:
            want = f"a list of {n} values" if n else "a list"
            col.bad_value(key, x, decl, f"wrong type: expected {want}, got {type(x).__name__}")
        return BAD
    if n is not None and len(x) != n:
        col.bad_value(key, x, decl, f"wrong vector length: expected {n} values, got {len(x)}")
        return BAD
    if len(x) < decl.min_len:
        col.bad_value(key, x, decl, f"too short: expected at least {decl.min_len} values, got {len(x)}")
        return BAD
    out = []
    ok = True
    for i, e in enumerate(x):
        if elem == "float":
            v = _check_float(col, key, e, decl, whole=x)
        elif elem == "int":
            v = _check_int(col, key, e, decl, whole=x)
        elif elem == "bool":
            v = e if isinstance(e, bool) else BAD
            if v is BAD:
                col.bad_value(key, x, decl, f"wrong type: element {i} is not true/false")
        else:  # "str"
            v = e if isinstance(e, str) else BAD
            if v is BAD:
                col.bad_value(key, x, decl, f"wrong type: element {i} is not a string")
            elif e in decl.planned:
                col.planned(key, e, decl)
                v = BAD
            elif decl.choices is not None and e not in decl.choices:
                col.unknown_name(key, e, decl)
                v = BAD
        if v is BAD:
            ok = False
            break
        out.append(v)
    return out if ok else BAD


def check_value(col: Collector, key: str, x: Any, decl: Key) -> Any:
    """Check one present value against its declaration; return it converted, or :data:`BAD`."""
    t = decl.type
    if t == "float":
        return _check_float(col, key, x, decl)
    if t == "int":
        return _check_int(col, key, x, decl)
    if t == "bool":
        if not isinstance(x, bool):
            col.bad_value(key, x, decl, f"wrong type: expected true or false, got {type(x).__name__}")
            return BAD
        return x
    if t == "str":
        if not isinstance(x, str):
            col.bad_value(key, x, decl, f"wrong type: expected a string, got {type(x).__name__}")
            return BAD
        if x in decl.planned:
            col.planned(key, x, decl)
            return BAD
        if decl.choices is not None and x not in decl.choices:
            col.unknown_name(key, x, decl)
            return BAD
        return x
    if t == "vec3":
        return _check_vector(col, key, x, decl, "float", 3)
    if t == "ivec3":
        return _check_vector(col, key, x, decl, "int", 3)
    if t == "bvec3":
        return _check_vector(col, key, x, decl, "bool", 3)
    if t == "floats":
        return _check_vector(col, key, x, decl, "float", None)
    if t == "strs":
        return _check_vector(col, key, x, decl, "str", None)
    if t == "vec3s":
        if not isinstance(x, list):
            col.bad_value(key, x, decl, "wrong type: expected a list of points")
            return BAD
        out = []
        for i, p in enumerate(x):
            v = _check_vector(col, f"{key}[{i}]", p, decl, "float", 3)
            if v is BAD:
                return BAD
            out.append(v)
        return out
    if t == "table":
        assert decl.sub is not None
        if not isinstance(x, dict):
            col.bad_value(key, x, decl, "wrong type: expected a table")
            return BAD
        return walk_table(col, decl.sub, x, key)
    if t == "tables":
        assert decl.sub is not None
        if not isinstance(x, list) or not all(isinstance(e, dict) for e in x):
            col.bad_value(key, x, decl, "wrong type: expected an array of tables ([[...]])")
            return BAD
        return [walk_table(col, decl.sub, e, f"{key}[{i}]") for i, e in enumerate(x)]
    raise AssertionError(f"unknown schema type {t}")


def walk_table(col: Collector, table: Table, data: dict, path: str) -> dict:
    """Check every key of ``data`` against ``table``; return the checked values with defaults filled.

    Keys that failed are left out (the problem is recorded in ``col``);
    :data:`DERIVED` keys that were not given are left out for the cross-field
    resolution to fill; :data:`OPTIONAL` keys stay absent when not given.

    Parameters
    ----------
    col : Collector
        Receives every problem.
    table : Table
        Declaration of the table.
    data : dict
        The table as parsed from TOML.
    path : str
        Dotted path of the table (``""`` for the root, ``"walls[0]"``).
    """
    names = table.names
    prefix = f"{path}." if path else ""
    where = f"[{path}]" if path else "the case file"
    for name in data:
        if name not in names:
            col.unknown_key(f"{prefix}{name}", name, names, where)

    kind = data.get("kind") if "kind" in names else None
    if kind is None and "kind" in names and "kind" not in data:
        # An absent kind with a default is that default: its keys are checked as such, so that `pieces` of a
        # motion whose kind was left out is refused instead of ignored by the "none" filled in below.
        d = table.key("kind").default
        if isinstance(d, str):
            kind = d
    if kind is not None:
        kind_decl = table.key("kind")
        if not isinstance(kind, str) or (kind_decl.choices is not None and kind not in kind_decl.choices):
            kind = None  # the bad kind itself is reported below; kind-specific checks are skipped
    out: dict[str, Any] = {}
    for decl in table.keys:
        key = f"{prefix}{decl.name}"
        used = decl.kinds is None or kind is None or kind in decl.kinds
        if decl.name in data:
            if decl.planned_key:
                col.planned(key, data[decl.name], decl)
                continue
            if not used:
                col.add(key, f"key '{decl.name}' is not used by kind = \"{kind}\" (it belongs to kind "
                             f"{' or '.join(repr(k) for k in decl.kinds)}); remove it ({decl.doc})")
                continue
            v = check_value(col, key, data[decl.name], decl)
            if v is not BAD:
                out[decl.name] = v
            continue
        if not used or (decl.kinds is not None and kind is None):
            continue
        if decl.default is REQUIRED or (kind is not None and kind in decl.required_kinds):
            ctx = f'for kind = "{kind}"' if decl.kinds is not None or decl.required_kinds else ""
            col.missing(key, decl, ctx)
        elif decl.default is DERIVED or decl.default is OPTIONAL:
            continue
        elif decl.type == "table":
            assert decl.sub is not None
            out[decl.name] = walk_table(col, decl.sub, {}, key)
        else:
            out[decl.name] = copy.deepcopy(decl.default)
    return out
