"""Aerodynamic drag, paper section II.A.5, Eqs (37)-(39).

A_e is a drag area (C_D A, m^2). The air velocity relative to the aircraft is the apparent wind over the
deck (true wind minus ship velocity, both in the deck frame) minus the aircraft's own velocity over the
deck; the paper neglects the last term (under 0.25 m/s against winds of 10 m/s and more), keeping it makes
drag strictly dissipative at no cost. The forces act at the two centres of pressure.
"""

from __future__ import annotations

import math

from ._jit import jit


@jit
def drag_force(relative_air_velocity, air_density, drag_area):
    """Drag force component, N, along one helicopter axis, Eq (38)/(39): 0.5 rho V |V| A_e."""
    return 0.5 * air_density * relative_air_velocity * abs(relative_air_velocity) * drag_area


@jit
def hangar_shelter(x, heading, nose, tail, door_x):
    """The part of the apparent wind (mean and gusts) that reaches the aircraft as it passes the hangar
    door, dimensionless in [0, 1]: the fraction of the folded outline's length (nose ahead of, tail behind
    the c.m., m) that lies outside the door plane x = door_x, along the deck x axis at c.m. x and heading,
    rad. An estimate (docs/model.md, "Wind"): the air inside the hangar moves with the ship, the air
    outside as the wind, and the drag of each part of the fuselage follows the air it is in; the flow's
    own turning into the door is not modelled."""
    c = abs(math.cos(heading))
    front = x + nose * c
    back = x - tail * c
    if front <= door_x:
        return 1.0
    if back >= door_x:
        return 0.0
    return (door_x - back) / (front - back)
