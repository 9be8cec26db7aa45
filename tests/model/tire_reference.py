"""The default tires and the hand calculations shared by the Smiley-Horne tire tests (test_tire_vertical,
test_tire_lateral, test_tire, test_tire_forces, test_tire_inputs): computed by hand from the corrected
equations of docs/model.md ("Tire, Eqs (16)-(31), (42)"), independently of the code under test.
"""

from __future__ import annotations

import math

from heliman_env.model.tire import SmileyHorneTire
from heliman_env.sim.validation.hand import HandTire, hand_tire

# Default tires (data/aircraft/sh60b.toml): width, radius, rated, inflation (gauge), C_tz, tau (type VII).
MAIN = dict(width=0.254, radius=0.33, rated=0.93e6, inflation=0.93e6, c_tz=0.03, tau=2.0)
TAIL = dict(width=0.152, radius=0.19, rated=0.86e6, inflation=0.86e6, c_tz=0.03, tau=2.0)
MAIN_STATIC = 30_780.0  # N per main tire
TAIL_STATIC = 13_365.0  # N per tail tire
MU = 0.5  # deck friction used in the transient checks


def rel(a: float, b: float) -> float:
    """Relative difference |a - b| / |b|."""
    return abs(a - b) / abs(b)


# ---------------------------------------------------------------------------------------------------
# Independent hand implementation of the corrected formulas: heliman_env/sim/validation/hand.py (hand_f1,
# hand_pressure, hand_fz, hand_deflection, hand_ly_shape, hand_tire), plus the few used only here
# ---------------------------------------------------------------------------------------------------


def hand_main(load: float) -> HandTire:
    """The hand properties of the default main tire at `load` N."""
    m = MAIN
    return hand_tire(load, m["width"], m["radius"], m["inflation"], m["rated"], m["c_tz"], m["tau"])


def hand_fss(n: float, load: float, mu: float, psi: float) -> float:
    """Eqs 24-25: sgn(psi) mu F_z (phi - 4 phi^3 / 27), saturated at phi = 1.5."""
    phi = n * abs(psi) / (mu * load)
    g = 1.0 if phi > 1.5 else phi - 4.0 * phi**3 / 27.0
    return math.copysign(mu * load * g, psi) if psi != 0.0 else 0.0


def main_tire() -> SmileyHorneTire:
    return SmileyHorneTire(
        width=0.254, radius=0.33, rated_pressure=0.93e6, inflation_pressure=0.93e6, tire_type="VII"
    )


def tail_tire() -> SmileyHorneTire:
    return SmileyHorneTire(
        width=0.152, radius=0.19, rated_pressure=0.86e6, inflation_pressure=0.86e6, tire_type="VII"
    )
