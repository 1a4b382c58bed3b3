"""Building blocks of the case schema: key declarations, ranges and sentinels.

The schema itself (every key of every section) is declared once, in
:mod:`grainflow.case.schema`, with the classes of this module. The validator
(:mod:`grainflow.case.validate`) and the documentation generator
(:mod:`grainflow.case.docgen`) both walk that one declaration, so the error
messages, the defaults and ``docs/case-reference.md`` cannot drift apart
(STYLE.md §2.5, §4.2).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Any

__all__ = ["REQUIRED", "DERIVED", "OPTIONAL", "Range", "Key", "Table", "TYPE_NAMES"]


class _Sentinel:
    """A named marker used in place of a default value."""

    def __init__(self, name: str) -> None:
        self._name = name

    def __repr__(self) -> str:
        return self._name


#: The key must be given in the case file.
REQUIRED = _Sentinel("REQUIRED")
#: The default is computed from other keys during resolution (see ``default_doc``).
DERIVED = _Sentinel("DERIVED")
#: The key may be left out; it then stays absent from the resolved case
#: (used for alternatives such as ``cells`` / ``cell_size``, ``radius`` / ``diameter``).
OPTIONAL = _Sentinel("OPTIONAL")

#: Human-readable names of the value types used in the schema.
TYPE_NAMES = {
    "float": "float",
    "int": "int",
    "bool": "bool",
    "str": "string",
    "vec3": "3 floats",
    "ivec3": "3 ints",
    "bvec3": "3 bools",
    "floats": "list of floats",
    "strs": "list of strings",
    "vec3s": "list of 3-float points",
    "table": "table",
    "tables": "array of tables",
}


def _fmt_num(x: float) -> str:
    """Short, exact-enough text for a bound or default (``5e+06`` → ``5e6``)."""
    if isinstance(x, bool):
        return "true" if x else "false"
    if isinstance(x, int):
        return str(x)
    if math.isinf(x):
        return "inf" if x > 0 else "-inf"
    text = f"{x:.6g}"
    if "e" in text:
        mant, exp = text.split("e")
        text = f"{mant}e{int(exp)}"
    return text


@dataclass(frozen=True)
class Range:
    """An allowed interval for a number (applied element-wise to vectors).

    Parameters
    ----------
    lo, hi : float or None
        Bounds; ``None`` means unbounded on that side.
    lo_open, hi_open : bool
        Whether the bound itself is excluded.
    """

    lo: float | None = None
    hi: float | None = None
    lo_open: bool = False
    hi_open: bool = False

    def contains(self, x: float) -> bool:
        """Return whether ``x`` lies in the interval."""
        if self.lo is not None and (x < self.lo or (self.lo_open and x == self.lo)):
            return False
        if self.hi is not None and (x > self.hi or (self.hi_open and x == self.hi)):
            return False
        return True

    def text(self) -> str:
        """The interval as written in messages and docs, e.g. ``(0.05, 1]`` or ``>= 5e6``."""
        if self.lo is not None and self.hi is not None:
            left = "(" if self.lo_open else "["
            right = ")" if self.hi_open else "]"
            return f"{left}{_fmt_num(self.lo)}, {_fmt_num(self.hi)}{right}"
        if self.lo is not None:
            return f"{'>' if self.lo_open else '>='} {_fmt_num(self.lo)}"
        if self.hi is not None:
            return f"{'<' if self.hi_open else '<='} {_fmt_num(self.hi)}"
        return "any"


def gt(x: float) -> Range:
    """Range ``> x``."""
    return Range(lo=x, lo_open=True)


def ge(x: float) -> Range:
    """Range ``>= x``."""
    return Range(lo=x)


@dataclass(frozen=True)
class Key:
    """One key of the case file: the single declaration of its meaning.

    Parameters
    ----------
    name : str
        The key as written in the TOML file (snake_case).
    type : str
        One of :data:`TYPE_NAMES`.
    unit : str
        SI unit of the value (``"-"`` for dimensionless numbers, ``""`` for
        strings, booleans and tables).
    doc : str
        One sentence saying what the key does; quoted in error messages.
    default : object
        The default value, or :data:`REQUIRED`, :data:`DERIVED`, :data:`OPTIONAL`.
    default_doc : str, optional
        How a :data:`DERIVED` default is computed (shown in the docs).
    range : Range, optional
        Allowed interval of a number, element-wise for vectors.
    choices : tuple of str, optional
        Allowed names of a model or mode.
    family : str, optional
        What the choices are (``"drag law"``), used in unknown-name messages.
    sub : Table, optional
        Declaration of a nested table (``type`` is ``"table"`` or ``"tables"``).
    kinds : tuple of str, optional
        The key is used only when the table's ``kind`` key is one of these;
        elsewhere giving it is an error.
    required_kinds : tuple of str, optional
        For these kinds the key must be given, whatever its default.
    allow_inf : bool
        Whether ``inf`` is an accepted value (e.g. the end of the last motion piece).
    min_len : int
        Minimum length of a list value.
    planned : tuple of str
        Names of the family that are declared but not implemented yet: a case that uses one is refused
        (by ``grainflow check`` and ``grainflow run`` alike) with the reason ``planned_doc``.
    planned_doc : str, optional
        Why the planned names or the planned key are refused (what is missing), quoted in the message.
    planned_key : bool
        The whole key is planned: giving it at all is refused with ``planned_doc``.
    """

    name: str
    type: str
    unit: str
    doc: str
    default: Any = REQUIRED
    default_doc: str | None = None
    range: Range | None = None
    choices: tuple[str, ...] | None = None
    family: str | None = None
    sub: "Table | None" = None
    kinds: tuple[str, ...] | None = None
    required_kinds: tuple[str, ...] = ()
    allow_inf: bool = False
    min_len: int = 0
    planned: tuple[str, ...] = ()
    planned_doc: str | None = None
    planned_key: bool = False

    def allowed_text(self) -> str:
        """The allowed values as one phrase (range, choices or type)."""
        if self.choices is not None:
            return "one of " + ", ".join(f'"{c}"' for c in self.choices)
        if self.range is not None:
            return self.range.text()
        return "any " + TYPE_NAMES[self.type]

    def default_text(self) -> str:
        """The default as shown in the docs."""
        if self.default is REQUIRED:
            return "required"
        if self.default is DERIVED:
            return self.default_doc or "derived"
        if self.default is OPTIONAL:
            return self.default_doc or "optional"
        if self.type == "table" and self.default == {}:
            return "table, see below"
        if self.type == "tables" and self.default == []:
            return "none"
        return format_value(self.default)


@dataclass(frozen=True)
class Table:
    """A TOML table (section or nested table) and its keys.

    Parameters
    ----------
    name : str
        Dotted documentation name (``"walls[].motion"``).
    doc : str
        One or two sentences on what the table holds.
    keys : tuple of Key
        Its keys, in documentation order.
    notes : tuple of str
        Longer remarks for the section's documentation page.
    """

    name: str
    doc: str
    keys: tuple[Key, ...]
    notes: tuple[str, ...] = field(default=())

    def key(self, name: str) -> Key:
        """Return the declaration of ``name`` (KeyError if unknown)."""
        for k in self.keys:
            if k.name == name:
                return k
        raise KeyError(name)

    @property
    def names(self) -> list[str]:
        """Names of the keys, in declaration order."""
        return [k.name for k in self.keys]


def format_value(v: Any) -> str:
    """TOML-like text of a value for messages and docs."""
    if isinstance(v, bool):
        return "true" if v else "false"
    if isinstance(v, int):
        return str(v)
    if isinstance(v, float):
        text = _fmt_num(v)
        # keep a float recognisable as one (4.0 is not the integer 4 in TOML)
        return text if any(c in text for c in ".ein") else text + ".0"
    if isinstance(v, str):
        return f'"{v}"'
    if isinstance(v, (list, tuple)):
        return "[" + ", ".join(format_value(x) for x in v) + "]"
    if isinstance(v, dict):
        return "{" + ", ".join(f"{k} = {format_value(x)}" for k, x in v.items()) + "}"
    return repr(v)
