"""Literature scaling laws of the planar collapse (grainflow.analysis.scaling) against docs/collapse.md §7."""

from __future__ import annotations

import math
import sys
from pathlib import Path

import pytest

sys.path.insert(0, str(Path(__file__).resolve().parents[2] / "python"))

from grainflow.analysis import scaling  # noqa: E402


def test_table_6_1_reproduces_the_spec_derived_predictions():
    # docs/collapse.md §7 / docs/collapse.md §7, a = 1.7, l0 = 6.2 cm: Lajeunesse 16.7 / 7.4 cm, Lube 18.8 / 7.7-8.4 cm
    # (printed to 0.1 cm, hence the 0.05 cm tolerance).
    la = scaling.lajeunesse_2005(1.7)
    assert 6.2 * (1 + la["runout"]) == pytest.approx(16.7, abs=0.05)
    assert 6.2 * la["height"] == pytest.approx(7.4, abs=0.05)
    lu = scaling.lube_2005(1.7)
    assert 6.2 * (1 + lu["runout"]) == pytest.approx(18.8, abs=0.05)
    assert 6.2 * lu["height"] == pytest.approx(7.7, abs=0.05)
    assert 6.2 * scaling.lube_2005(1.7, c2=1.1)["height"] == pytest.approx(8.4, abs=0.05)


def test_regimes_and_the_lube_transition():
    assert scaling.lajeunesse_2005(0.5)["height"] == pytest.approx(0.5)
    assert scaling.lajeunesse_2005(4.0)["runout"] == pytest.approx(4.0 ** (2 / 3))
    assert math.isnan(scaling.lube_2005(2.0)["runout"])  # no law between a = 1.8 and 2.8
    assert scaling.lube_2005(3.0)["runout"] == pytest.approx(1.9 * 3.0 ** (2 / 3))
    assert scaling.lube_2005(1.0)["height"] == pytest.approx(1.0)
    with pytest.raises(ValueError):
        scaling.lube_2005(-1.0)


def test_balmforth_exponents_and_implied_constants_round_trip():
    # Balmforth & Kerswell: H/h_inf ~ a^0.6, so h_inf/l0 ~ a^0.4 (a = H/l0).
    p = scaling.balmforth_2005(2.0, c_runout=1.5, c_height=0.9)
    assert p["height"] / scaling.balmforth_2005(1.0, c_runout=1.5, c_height=0.9)["height"] == pytest.approx(2**0.4)
    c = scaling.implied_balmforth_constants(2.0, p["runout"], p["height"])
    assert c["c_runout"] == pytest.approx(1.5) and c["c_height"] == pytest.approx(0.9)


def test_predictions_table_lists_every_law_with_a_note():
    rows = scaling.predictions(1.7, 0.062)
    assert len(rows) == 5 and all(r["note"] for r in rows)
    assert rows[0]["l_inf"] == pytest.approx(0.167, abs=5e-4)
