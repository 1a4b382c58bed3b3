"""Case-file errors: collected while validating, raised once with every problem listed."""

from __future__ import annotations

import difflib
import re
from dataclasses import dataclass
from typing import Any

from .spec import Key, format_value

__all__ = ["CaseError", "Problem", "Collector", "nearest", "lookup"]

_MISSING = object()


@dataclass(frozen=True)
class Problem:
    """One problem found in a case file.

    Parameters
    ----------
    key : str
        Dotted path of the key (``materials[0].youngs_modulus``).
    message : str
        The complete one-problem text (without the file name).
    """

    key: str
    message: str


class CaseError(ValueError):
    """A case file is invalid; the message lists every problem found.

    Each problem names the file, the key (dotted path), the value, what is
    allowed (range or names) with the unit, and the key's description.

    Attributes
    ----------
    source : str
        The case file (or ``"<dict>"``).
    problems : list of Problem
        The problems, in the order found.
    """

    def __init__(self, source: str, problems: list[Problem]) -> None:
        self.source = source
        self.problems = list(problems)
        n = len(self.problems)
        head = f"{source}: {n} error{'s' if n != 1 else ''} in case file"
        body = "\n".join(f"  {source}: {p.message}" for p in self.problems)
        super().__init__(f"{head}\n{body}")

    @property
    def keys(self) -> list[str]:
        """Dotted paths of the keys with problems."""
        return [p.key for p in self.problems]


def nearest(word: str, candidates: list[str] | tuple[str, ...]) -> str | None:
    """Closest candidate to ``word`` by difflib similarity, or None if nothing is close."""
    matches = difflib.get_close_matches(word, list(candidates), n=1, cutoff=0.6)
    if not matches:
        lowered = {c.lower(): c for c in candidates}
        matches = difflib.get_close_matches(word.lower(), list(lowered), n=1, cutoff=0.6)
        matches = [lowered[m] for m in matches]
    return matches[0] if matches else None


def lookup(key: str) -> Key | None:
    """Declaration of a dotted key path such as ``walls[1].motion.pieces[0].t1`` (None if unknown)."""
    from .schema import ROOT  # local import: the schema module imports nothing from here

    table, decl = ROOT, None
    for part in re.sub(r"\[\d*\]", "", key).split("."):
        if table is None:
            return None
        try:
            decl = table.key(part)
        except KeyError:
            return None
        table = decl.sub
    return decl


class Collector:
    """Gathers problems during validation so that all of them are reported at once."""

    def __init__(self, source: str) -> None:
        self.source = source
        self.problems: list[Problem] = []

    def __len__(self) -> int:
        return len(self.problems)

    def add(self, key: str, text: str) -> None:
        """Record a problem with a free-form text.

        ``key`` is prepended (a text that starts with ``"= value"`` reads as
        ``key = value: ...``) and the key's one-sentence description is appended.
        """
        sep = " " if text.startswith("= ") else ": "
        decl = lookup(key)
        doc = f" ({decl.doc})" if decl is not None and decl.doc not in text else ""
        self.problems.append(Problem(key, f"{key}{sep}{text}{doc}"))

    def bad_value(self, key: str, value: Any, decl: Key | None, reason: str, *,
                  allowed: str | None = None, unit: str | None = None) -> None:
        """Record a value problem: key = value, reason, allowed range with unit, description."""
        unit = decl.unit if (unit is None and decl is not None) else unit
        allowed = decl.allowed_text() if (allowed is None and decl is not None) else allowed
        parts = [f"{key} = {format_value(value)}: {reason}"]
        if allowed:
            u = f" [{unit}]" if unit and unit != "-" else (" [-]" if unit == "-" else "")
            parts.append(f"allowed: {allowed}{u}")
        if decl is not None:
            parts.append(f"({decl.doc})")
        self.problems.append(Problem(key, "; ".join(parts[:2]) + (" " + parts[2] if len(parts) > 2 else "")))

    def missing(self, key: str, decl: Key, context: str = "") -> None:
        """Record a missing required key."""
        unit = f" [{decl.unit}]" if decl.unit and decl.unit != "-" else ""
        ctx = f" {context}" if context else ""
        self.problems.append(Problem(
            key, f"{key}: missing required key{ctx}; expected {decl.allowed_text()}{unit} ({decl.doc})"))

    def unknown_key(self, key: str, name: str, valid: list[str], where: str) -> None:
        """Record an unknown key with a did-you-mean and the valid keys of its table."""
        guess = nearest(name, valid)
        hint = f" did you mean '{guess}'?" if guess else ""
        what = "section" if where == "the case file" else "key"
        self.problems.append(Problem(
            key, f"{key}: unknown {what} '{name}' in {where};{hint} valid: {', '.join(valid)}"))

    def unknown_name(self, key: str, value: str, decl: Key) -> None:
        """Record an unknown model/mode name with the nearest match and the valid names."""
        assert decl.choices is not None
        guess = nearest(value, decl.choices)
        hint = f" did you mean '{guess}'?" if guess else ""
        family = decl.family or "name"
        self.problems.append(Problem(
            key, f"{key} = {format_value(value)}: unknown {family};{hint} valid names: "
                 f"{', '.join(decl.choices)} ({decl.doc})"))

    def planned(self, key: str, value: Any, decl: Key) -> None:
        """Record a value (or key) that is declared as planned but not implemented in this version."""
        what = f"{key} = {format_value(value)}" if not decl.planned_key else f"{key}"
        allowed = decl.allowed_text() if not decl.planned_key else "leave the key out"
        self.problems.append(Problem(
            key, f"{what}: planned, not available in this version ({decl.planned_doc or 'not implemented yet'}); "
                 f"allowed: {allowed} ({decl.doc})"))

    def raise_if_any(self) -> None:
        """Raise one :class:`CaseError` listing every recorded problem, if there is any."""
        if self.problems:
            raise CaseError(self.source, self.problems)
