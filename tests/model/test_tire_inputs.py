"""The Smiley-Horne tire's input checks: its type, its dimensions and the loads it is asked for.

Every expected value is computed by hand from the corrected equations of docs/model.md ("Tire, Eqs
(16)-(31), (42)"), here, in tests/model/tire_reference.py or in heliman_env/sim/validation/hand.py (plain
Python and `math`, shared with `heliman validate`), or is an invariant of the equations; nothing the code
under test returns is used as its own reference. The tire kernels are fed hand-computed tire properties where
they need them.
"""

from __future__ import annotations

import math

import pytest

from heliman_env.model.tire import SmileyHorneTire
from heliman_env.sim.validation.hand import hand_fz
from tests.model.tire_reference import MAIN, main_tire

# ---------------------------------------------------------------------------------------------------
# 9. Input validation
# ---------------------------------------------------------------------------------------------------


def test_bad_tire_type() -> None:
    with pytest.raises(ValueError, match=r"tire_type.*'II'"):
        SmileyHorneTire(
            width=0.254, radius=0.33, rated_pressure=0.93e6, inflation_pressure=0.93e6, tire_type="II"
        )


@pytest.mark.parametrize("field", ["width", "radius", "rated_pressure", "inflation_pressure"])
@pytest.mark.parametrize("bad", [-0.254, 0.0, math.nan])
def test_non_positive_dimensions(field: str, bad: float) -> None:
    kwargs: dict[str, float] = dict(
        width=0.254, radius=0.33, rated_pressure=0.93e6, inflation_pressure=0.93e6
    )
    kwargs[field] = bad
    with pytest.raises(ValueError, match=f"{field}={bad!r}"):
        SmileyHorneTire(**kwargs)


@pytest.mark.parametrize("load", [0.0, -100.0, math.nan, math.inf])
def test_bad_load(load: float) -> None:
    with pytest.raises(ValueError, match="load"):
        main_tire().at_load(load)


def test_load_beyond_range() -> None:
    m = MAIN
    fmax = hand_fz(0.2 * 0.66, m["width"], m["radius"], m["inflation"], m["rated"], m["c_tz"])
    with pytest.raises(ValueError, match=r"load=1\.5e\+06"):
        main_tire().at_load(1.5e6)
    with pytest.raises(ValueError, match="load"):
        main_tire().at_load(1.001 * fmax)
